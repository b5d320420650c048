/// @file
/// Registration of the `talon` subcommands: each adds its subcommand trees to the application;
/// the callbacks throw talon::InputError on bad input.
#pragma once

#include <CLI/CLI.hpp>

namespace talon::cli {

/// `talon plan`, `simulate`, `sim export-mjcf`, `view`, `robot ik|fk` (plan_commands.cc).
void registerPlanCommands(CLI::App& app);
/// `talon dataset offline|critic`, `train prior|critic`, `evolve` (learn_commands.cc).
void registerLearnCommands(CLI::App& app);
/// `talon eval ...`, `experiment ...`, `bench ...`, `reproduce` (study_commands.cc).
void registerStudyCommands(CLI::App& app);
/// `talon config show`, `calibrate` (settings_commands.cc).
void registerSettingsCommands(CLI::App& app);
/// `talon mission`, `eval mission` (mission_commands.cc; after registerStudyCommands).
void registerMissionCommands(CLI::App& app);
/// `talon moving`, `eval moving` (moving_commands.cc; after registerStudyCommands).
void registerMovingCommands(CLI::App& app);

}  // namespace talon::cli
