add_executable(talon_bench_foundation bench_foundation.cc)
target_link_libraries(talon_bench_foundation PRIVATE talon::robot talon::traj benchmark::benchmark
                      benchmark::benchmark_main)

add_executable(talon_bench_learn bench_learn.cc)
target_link_libraries(talon_bench_learn PRIVATE talon::learn benchmark::benchmark benchmark::benchmark_main)

add_executable(talon_bench_critic bench_critic.cc)
target_link_libraries(talon_bench_critic PRIVATE talon::critic talon::planner benchmark::benchmark
                      benchmark::benchmark_main)
