// The direction options of `synth` and `live` (synthesis::DirectionParams): --style,
// --style-weight, --activity; docs/synthesis.md, "Directing the motion".
#pragma once

#include <CLI/CLI.hpp>

#include "headmotion/database/database.h"
#include "headmotion/synthesis/params.h"

namespace headmotion::cli {

// Adds --style, --style-weight and --activity to `command`, filling `direction`.
void AddDirectionOptions(CLI::App* command, synthesis::DirectionParams* direction);

// Checks the direction against the opened database before any work (an unknown style lists
// the database's styles); prints the one error line and returns the exit code, 0 when valid.
int CheckDirection(const database::Database& db, const synthesis::DirectionParams& direction);

}  // namespace headmotion::cli
