#include "speech_options.h"

#include <cstdlib>

#include "command.h"
#include "headmotion/database/database.h"

namespace headmotion::cli {

void AddSpeechOptions(CLI::App* command, SpeechArgs* args) {
  command->add_option("--db", args->database,
                      "Analyse the speech as this motion database does (default: the built-in "
                      "one)");
  command->add_option("--floor", args->floor_hz,
                      "Pitch tracker floor in Hz (default: the database's)");
  command->add_option("--ceiling", args->ceiling_hz,
                      "Pitch tracker ceiling in Hz (default: the database's)");
}

Result<prosody::SpeechParams> ToSpeechParams(const SpeechArgs& args) {
  prosody::SpeechParams params;
  std::string path = args.database;
  if (path.empty()) {
    const char* env = std::getenv("HEADMOTION_DB");
    Result<std::string> found = database::FindDefaultDatabase();
    if (found) {
      path = *found;
    } else if (env != nullptr && *env != '\0') {
      return found.error();  // A database was named, but it is not there.
    } else {
      ReportWarning("no motion database found; the speech is analysed with the default "
                    "parameters");
    }
  }
  if (!path.empty()) {
    Result<database::Database> db = database::Database::Open(path);
    if (!db) return db.error();
    params = db->build().params.speech();
  }
  if (args.floor_hz) params.pitch.floor_hz = *args.floor_hz;
  if (args.ceiling_hz) params.pitch.ceiling_hz = *args.ceiling_hz;
  return params;
}

}  // namespace headmotion::cli
