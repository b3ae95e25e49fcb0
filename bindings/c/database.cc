// Databases through the C API: open, the built-in one, build from a manifest, describe.
#include <cstdlib>
#include <cstring>

#include "c_api.h"

namespace headmotion::capi {

hm_status CopyOut(const std::string& text, char** out) {
  char* copy = static_cast<char*>(std::malloc(text.size() + 1));
  if (copy == nullptr) return SetError(HM_ERROR_OUT_OF_MEMORY, "out of memory");
  std::memcpy(copy, text.c_str(), text.size() + 1);
  *out = copy;
  return HM_OK;
}

namespace {

hm_status Wrap(Result<bindings::DatabasePtr> db, hm_database** out) {
  if (!db) return SetError(db.error());
  *out = new hm_database{std::move(*db)};
  return HM_OK;
}

const hm_build_params kBuildDefaults = {
    .struct_size = sizeof(hm_build_params),
    .output_path = nullptr,
    .exclude = nullptr,
    .exclude_count = 0,
    .mirror = 1,
    .jobs = 0,
};

}  // namespace
}  // namespace headmotion::capi

using namespace headmotion;
using namespace headmotion::capi;

extern "C" {

hm_status hm_database_open(const char* path, hm_database** out) {
  return Guard([&] {
    if (path == nullptr) return Invalid("hm_database_open: path is NULL");
    if (out == nullptr) return Invalid("hm_database_open: out is NULL");
    return Wrap(bindings::OpenDatabase(path), out);
  });
}

hm_status hm_database_open_default(hm_database** out) {
  return Guard([&] {
    if (out == nullptr) return Invalid("hm_database_open_default: out is NULL");
    return Wrap(bindings::OpenDefaultDatabase(), out);
  });
}

hm_status hm_build_params_init(hm_build_params* params, size_t struct_size) {
  return Guard([&] {
    return InitParams(params, struct_size, kBuildDefaults, sizeof(hm_build_params),
                      "hm_build_params");
  });
}

hm_status hm_database_build(const char* manifest_path, const hm_build_params* params,
                            hm_database** out) {
  return Guard([&] {
    if (manifest_path == nullptr) return Invalid("hm_database_build: manifest_path is NULL");
    if (out == nullptr) return Invalid("hm_database_build: out is NULL");
    hm_build_params p;
    if (hm_status s =
            ReadParams(params, kBuildDefaults, sizeof(hm_build_params), "hm_build_params", p);
        s != HM_OK) {
      return s;
    }
    bindings::BuildRequest request;
    request.manifest = manifest_path;
    request.output = OrDefault(p.output_path, "");
    if (p.exclude_count > 0 && p.exclude == nullptr) {
      return Invalid("hm_build_params.exclude is NULL but exclude_count is not 0");
    }
    for (size_t i = 0; i < p.exclude_count; ++i) {
      if (p.exclude[i] == nullptr) return Invalid("hm_build_params.exclude holds a NULL id");
      request.exclude.emplace_back(p.exclude[i]);
    }
    request.mirror = p.mirror != 0;
    request.jobs = p.jobs;
    return Wrap(bindings::BuildDatabase(request, nullptr), out);
  });
}

const char* hm_database_path(const hm_database* db) {
  return db != nullptr ? db->db->file.c_str() : nullptr;
}

size_t hm_database_take_count(const hm_database* db) {
  return db != nullptr ? db->db->db.take_count() : 0;
}

size_t hm_database_phrase_count(const hm_database* db) {
  return db != nullptr ? db->db->db.phrase_count() : 0;
}

size_t hm_database_segment_count(const hm_database* db) {
  return db != nullptr ? db->db->db.segment_count() : 0;
}

hm_status hm_database_info_json(const hm_database* db, char** json) {
  return Guard([&] {
    if (db == nullptr) return Invalid("hm_database_info_json: db is NULL");
    if (json == nullptr) return Invalid("hm_database_info_json: json is NULL");
    return CopyOut(bindings::DatabaseInfoJson(*db->db), json);
  });
}

void hm_database_free(hm_database* db) { delete db; }

}  // extern "C"
