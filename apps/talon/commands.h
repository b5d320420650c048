/// @file
/// Registration of the `talon` subcommands. Each register function adds one subcommand tree
/// to the application; the callbacks throw talon::InputError on bad input.
#pragma once

#include <CLI/CLI.hpp>

namespace talon::cli {

/// `talon robot ik|fk`: delta-arm kinematics of the default (or a given) robot.
void registerRobotCommands(CLI::App& app);
/// `talon bench plan`: planner benchmark over sampled conditions.
void registerBenchCommands(CLI::App& app);

}  // namespace talon::cli
