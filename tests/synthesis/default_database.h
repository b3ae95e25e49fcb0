// The built-in default database for the synthesis tests on real data: opened once per test
// process and shared read-only, null when the build made none (HEADMOTION_DEFAULT_DB=OFF).
#pragma once

#include <filesystem>

#include "headmotion/core/result.h"
#include "headmotion/database/database.h"

namespace headmotion::synthesis {

inline const database::Database* DefaultDatabaseOrNull() {
  static const database::Database* db = []() -> const database::Database* {
    if (!std::filesystem::exists(HEADMOTION_DEFAULT_DB_FILE)) return nullptr;
    Result<database::Database> r = database::Database::Open(HEADMOTION_DEFAULT_DB_FILE);
    HM_ASSERT(r.ok());
    return new database::Database(std::move(*r));  // Lives as long as the process.
  }();
  return db;
}

}  // namespace headmotion::synthesis
