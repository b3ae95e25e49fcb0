// What every command checks before any work: strict numbers with readable limits, inputs
// and outputs that are distinct files, audio arguments that may be pipes.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "headmotion/core/file_safety.h"
#include "headmotion/core/result.h"

namespace headmotion::cli {

// A whole number in [lo, hi] written in decimal digits (a sign only for negative lo): refuses
// "-1" for an unsigned option, "1e23", "18446744073709551616" and "2.5", naming the limits.
CLI::Validator WholeNumber(long long lo, long long hi);
// Any 64-bit unsigned value in decimal digits (seeds).
CLI::Validator Unsigned64();
// A finite number in [lo, hi], the limits printed readably ("at most 1000", not 300 digits).
CLI::Validator Number(double lo, double hi);

// Refuses (one line on stderr, returns the exit code) a run whose outputs are the same file as
// an input or as each other; 0 when they are distinct.
int CheckFiles(const std::vector<FileUse>& files);
// Appends the files that the --send URLs write (jsonl:FILE) as outputs, for CheckFiles. The
// URLs have been checked (live::SenderSet::Check).
void AddSenderOutputs(const std::vector<std::string>& urls, std::vector<FileUse>& files);

// An audio argument opened for the library: pipes, devices and "-" (standard input) are read
// once into a temporary file (core/file_safety.h ReadableInput).
Result<ReadableInput> OpenAudioArgument(const std::string& path);

}  // namespace headmotion::cli
