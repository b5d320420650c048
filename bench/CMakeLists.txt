add_executable(talon_bench_foundation bench_foundation.cc)
target_link_libraries(talon_bench_foundation PRIVATE talon::robot talon::traj benchmark::benchmark
                      benchmark::benchmark_main)
