// How the figure commands (`plot-pitch`, `plot-motion`) analyse speech: with the pitch and
// segmentation parameters of a motion database, so that a figure shows the segments `synth`
// uses with that database.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "headmotion/core/result.h"
#include "headmotion/prosody/analysis.h"

namespace headmotion::cli {

struct SpeechArgs {
  std::string database;             // --db; empty: the built-in one.
  std::optional<double> floor_hz;   // --floor / --ceiling override the database's pitch range.
  std::optional<double> ceiling_hz;
};

// Adds --db, --floor and --ceiling to `command`.
void AddSpeechOptions(CLI::App* command, SpeechArgs* args);

// The database's analysis parameters with the overrides. Without --db and without a built-in
// database, the library's defaults (the built-in database is built with them) and a warning.
Result<prosody::SpeechParams> ToSpeechParams(const SpeechArgs& args);

}  // namespace headmotion::cli
