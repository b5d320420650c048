/// @file
/// Registration of the `talon` subcommands. Each register function adds one subcommand tree
/// to the application; the callbacks throw talon::InputError on bad input.
#pragma once

#include <CLI/CLI.hpp>

namespace talon::cli {

/// `talon robot ik|fk`: delta-arm kinematics of the default (or a given) robot.
void registerRobotCommands(CLI::App& app);
/// `talon plan`: plan one grasp and write the trajectory file (and a picture).
void registerPlanCommands(CLI::App& app);
/// `talon calibrate`: tau_J from heuristic runs and the usable check.
void registerCalibrateCommands(CLI::App& app);
/// `talon experiment landscape`: local solutions under the progressive objectives.
void registerExperimentCommands(CLI::App& app);
/// `talon simulate` and `talon sim export-mjcf`: closed-loop rollouts in MuJoCo.
void registerSimulateCommands(CLI::App& app);
/// `talon dataset offline`, `talon train prior`, `talon evolve`, `talon eval init`.
void registerLearnCommands(CLI::App& app);
/// `talon bench plan|sim`: planner and simulator benchmarks over sampled conditions.
void registerBenchCommands(CLI::App& app);
/// `talon dataset critic` (after registerLearnCommands: it adds to `dataset`).
void registerCriticCommands(CLI::App& app);
/// `talon reproduce`: every experiment from the shipped models, resumable.
void registerReproduceCommands(CLI::App& app);
/// `talon config show`: the fields of a settings file.
void registerConfigCommands(CLI::App& app);
/// `talon view`: the browser viewer page.
void registerViewCommands(CLI::App& app);

}  // namespace talon::cli
