/* The C API as a C11 program uses it (compiled with -std=c11 -pedantic -Werror): every entry
 * point, its bad arguments, and its results against the CLI's files for the same input, on a
 * real recording of the shared corpus. Run under AddressSanitizer too (the asan preset), where a
 * leak or a use after free through the handles fails the test.
 *
 * HM_TEST_SHARED_DIR (the reference data) and HM_TEST_CLI (the headmotion binary) come from the
 * build; the checks on real data are skipped, with a note, when the corpus is absent. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <pthread.h>
#include <sndfile.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "headmotion/c/headmotion.h"

static int g_failures = 0;
static char g_tmp[256];

#define CHECK(cond)                                                            \
  do {                                                                         \
    if (!(cond)) {                                                             \
      fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      ++g_failures;                                                            \
    }                                                                          \
  } while (0)

/* A call that must succeed; the test goes on either way. */
#define CHECK_OK(call)                                                                       \
  do {                                                                                       \
    hm_status status_ = (call);                                                              \
    if (status_ != HM_OK) {                                                                  \
      fprintf(stderr, "%s:%d: %s failed: %s: %s\n", __FILE__, __LINE__, #call,               \
              hm_status_name(status_), hm_last_error());                                     \
      ++g_failures;                                                                          \
    } else if (hm_last_error()[0] != '\0') {                                                 \
      fprintf(stderr, "%s:%d: %s succeeded with a message: %s\n", __FILE__, __LINE__, #call, \
              hm_last_error());                                                              \
      ++g_failures;                                                                          \
    }                                                                                        \
  } while (0)

/* A call that must fail with `code` and a message holding `words`. */
#define CHECK_FAILS(call, code, words)                                                           \
  do {                                                                                           \
    hm_status status_ = (call);                                                                  \
    if (status_ != (code) || hm_last_error_code() != (code) ||                                   \
        strstr(hm_last_error(), (words)) == NULL) {                                              \
      fprintf(stderr, "%s:%d: %s gave %s \"%s\", expected %s with \"%s\"\n", __FILE__, __LINE__, \
              #call, hm_status_name(status_), hm_last_error(), hm_status_name(code), (words));   \
      ++g_failures;                                                                              \
    }                                                                                            \
  } while (0)

static char* Path(const char* dir, const char* name) {
  static char buffers[8][512];
  static int next = 0;
  char* out = buffers[next++ % 8];
  snprintf(out, 512, "%s/%s", dir, name);
  return out;
}

static int Exists(const char* path) {
  struct stat st;
  return stat(path, &st) == 0;
}

static char* ReadAll(const char* path, size_t* size) {
  FILE* f = fopen(path, "rb");
  char* data = NULL;
  long n = 0;
  if (f == NULL) return NULL;
  if (fseek(f, 0, SEEK_END) == 0) n = ftell(f);
  rewind(f);
  data = malloc((size_t)n + 1);
  if (data != NULL && fread(data, 1, (size_t)n, f) != (size_t)n) {
    free(data);
    data = NULL;
  }
  fclose(f);
  if (data != NULL) {
    data[n] = '\0';
    *size = (size_t)n;
  }
  return data;
}

/* The CLI with `args` (a shell command line), its standard output discarded. */
static int RunCli(const char* args) {
  char command[4096];
  int status = 0;
  snprintf(command, sizeof command, "'%s' %s > /dev/null", HM_TEST_CLI, args);
  status = system(command);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* The bytes of a file equal `size` bytes at `data`. */
static int SameAsFile(const char* path, const unsigned char* data, size_t size) {
  size_t file_size = 0;
  char* file = ReadAll(path, &file_size);
  int same = file != NULL && file_size == size && memcmp(file, data, size) == 0;
  if (!same) fprintf(stderr, "  %s differs (%zu bytes, %zu expected)\n", path, file_size, size);
  free(file);
  return same;
}

static int SameArrays(const double* a, const double* b, size_t n) {
  if (a == NULL || b == NULL) return a == b;
  return memcmp(a, b, n * sizeof(double)) == 0;
}

/* Every pose array of two motions equal bit for bit. */
static int SameMotion(const hm_motion* a, const hm_motion* b) {
  size_t n = hm_motion_frame_count(a);
  return n == hm_motion_frame_count(b) && hm_motion_fps(a) == hm_motion_fps(b) &&
         SameArrays(hm_motion_times(a), hm_motion_times(b), n) &&
         SameArrays(hm_motion_quaternions(a), hm_motion_quaternions(b), 4 * n) &&
         SameArrays(hm_motion_euler_deg(a), hm_motion_euler_deg(b), 3 * n) &&
         SameArrays(hm_motion_translation_m(a), hm_motion_translation_m(b), 3 * n);
}

/* Decoded samples of a mono audio file (libsndfile, as the library decodes it). */
static float* Decode(const char* path, size_t* frames, double* rate) {
  SF_INFO info;
  SNDFILE* f = NULL;
  float* samples = NULL;
  memset(&info, 0, sizeof info);
  f = sf_open(path, SFM_READ, &info);
  if (f == NULL || info.channels != 1) {
    if (f != NULL) sf_close(f);
    return NULL;
  }
  samples = malloc((size_t)info.frames * sizeof(float));
  if (samples != NULL) *frames = (size_t)sf_readf_float(f, samples, info.frames);
  *rate = info.samplerate;
  sf_close(f);
  return samples;
}

/* ---- Without data ------------------------------------------------------------------------ */

static void TestVersions(void) {
  char expected[64];
  snprintf(expected, sizeof expected, "%d.%d.%d", hm_version_major(), hm_version_minor(),
           hm_version_patch());
  CHECK(strcmp(hm_version(), expected) == 0);
  CHECK(hm_abi_version() == HM_ABI_VERSION);
  CHECK(strcmp(hm_status_name(HM_OK), "ok") == 0);
  CHECK(strcmp(hm_status_name(HM_ERROR_FORMAT), "format") == 0);
  CHECK(strcmp(hm_status_name((hm_status)77), "unknown") == 0);
  hm_free(NULL);
}

static void TestNullArguments(void) {
  hm_database* db = NULL;
  hm_motion* motion = NULL;
  hm_pitch* pitch = NULL;
  hm_stream* stream = NULL;
  char* text = NULL;
  unsigned char* bytes = NULL;
  size_t size = 0, count = 0;
  float samples[4] = {0, 0, 0, 0};
  hm_pose pose;
  CHECK_FAILS(hm_database_open(NULL, &db), HM_ERROR_INVALID_ARGUMENT, "path is NULL");
  CHECK_FAILS(hm_database_open("x.hmdb", NULL), HM_ERROR_INVALID_ARGUMENT, "out is NULL");
  CHECK_FAILS(hm_database_open_default(NULL), HM_ERROR_INVALID_ARGUMENT, "NULL");
  CHECK_FAILS(hm_database_build(NULL, NULL, &db), HM_ERROR_INVALID_ARGUMENT, "NULL");
  CHECK_FAILS(hm_database_info_json(NULL, &text), HM_ERROR_INVALID_ARGUMENT, "db is NULL");
  CHECK_FAILS(hm_synthesize_file(NULL, "a.wav", NULL, &motion), HM_ERROR_INVALID_ARGUMENT,
              "db is NULL");
  CHECK_FAILS(hm_synthesize_samples(NULL, samples, 4, 1, 16000, NULL, &motion),
              HM_ERROR_INVALID_ARGUMENT, "db is NULL");
  CHECK_FAILS(hm_stream_create(NULL, 16000, NULL, NULL, &stream), HM_ERROR_INVALID_ARGUMENT,
              "db is NULL");
  CHECK_FAILS(hm_stream_push(NULL, samples, 4, 1), HM_ERROR_INVALID_ARGUMENT, "stream is NULL");
  CHECK_FAILS(hm_stream_finish(NULL), HM_ERROR_INVALID_ARGUMENT, "stream is NULL");
  CHECK_FAILS(hm_stream_pull(NULL, &pose, 1, &count), HM_ERROR_INVALID_ARGUMENT, "NULL");
  CHECK_FAILS(hm_stream_motion(NULL, &motion), HM_ERROR_INVALID_ARGUMENT, "NULL");
  CHECK_FAILS(hm_pitch_track_file(NULL, NULL, &pitch), HM_ERROR_INVALID_ARGUMENT, "NULL");
  CHECK_FAILS(hm_pitch_track_samples(NULL, 4, 1, 16000, NULL, &pitch), HM_ERROR_INVALID_ARGUMENT,
              "samples is NULL");
  CHECK_FAILS(hm_pitch_write(NULL, "p.csv", HM_PITCH_FORMAT_AUTO), HM_ERROR_INVALID_ARGUMENT,
              "NULL");
  CHECK_FAILS(hm_import_motion(NULL, NULL, &motion), HM_ERROR_INVALID_ARGUMENT, "NULL");
  CHECK_FAILS(hm_motion_write(NULL, "m.bvh", HM_FORMAT_AUTO, NULL), HM_ERROR_INVALID_ARGUMENT,
              "NULL");
  CHECK_FAILS(hm_motion_encode(NULL, HM_FORMAT_CSV, NULL, &bytes, &size), HM_ERROR_INVALID_ARGUMENT,
              "NULL");
  CHECK_FAILS(hm_motion_explanation_json(NULL, &text), HM_ERROR_INVALID_ARGUMENT, "NULL");
  CHECK_FAILS(hm_motion_create(1, 30, 0, NULL, NULL, NULL, &motion), HM_ERROR_INVALID_ARGUMENT,
              "NULL");
  CHECK_FAILS(hm_synthesis_params_init(NULL, sizeof(hm_synthesis_params)),
              HM_ERROR_INVALID_ARGUMENT, "NULL");
  /* Accessors of a NULL handle give nothing; frees of NULL do nothing. */
  CHECK(hm_motion_frame_count(NULL) == 0 && hm_motion_quaternions(NULL) == NULL);
  CHECK(hm_motion_warning(NULL, 0) == NULL && hm_motion_valid(NULL) == NULL);
  CHECK(hm_pitch_frame_count(NULL) == 0 && hm_pitch_f0_hz(NULL) == NULL);
  CHECK(hm_database_path(NULL) == NULL && hm_database_take_count(NULL) == 0);
  CHECK(hm_stream_available(NULL) == 0 && hm_stream_latency_s(NULL) == 0.0);
  hm_database_free(NULL);
  hm_motion_free(NULL);
  hm_pitch_free(NULL);
  hm_stream_free(NULL);
  CHECK(db == NULL && motion == NULL && pitch == NULL && stream == NULL && text == NULL);
}

static void TestParamStructs(void) {
  hm_synthesis_params p = hm_synthesis_params_default();
  unsigned char bigger[sizeof(hm_synthesis_params) + 16];
  hm_export_options e = hm_export_options_default();
  hm_pitch_params pp = hm_pitch_params_default();
  hm_import_options io = hm_import_options_default();
  hm_stream_params sp = hm_stream_params_default();
  hm_build_params bp = hm_build_params_default();
  CHECK(p.struct_size == sizeof p && p.fps == 30.0 && p.seed == 0 && p.intensity == 1.0);
  CHECK(p.still == 0 && p.translation == 1 && p.tunable_count == 0);
  CHECK(e.translation == 1 && e.rotation_order == HM_ROTATION_YXZ && e.gltf_mesh == 1);
  CHECK(e.bvh_metres_per_unit == 0.01 && e.bvh_decimals == 6 && e.joint_name == NULL);
  CHECK(pp.floor_hz == 75.0 && pp.ceiling_hz == 600.0 && pp.max_candidates == 15);
  CHECK(pp.single_pass == 0 && fabs(pp.time_step_s - 1.0 / 120.0) < 1e-15);
  CHECK(io.format == NULL && io.marker_count == 0 && io.fps == 0.0);
  CHECK(sp.lookahead_s == 0.12 && sp.keep == 0);
  CHECK(bp.mirror == 1 && bp.jobs == 0 && bp.output_path == NULL);
  CHECK_FAILS(hm_synthesis_params_init(&p, 4), HM_ERROR_INVALID_ARGUMENT, "smaller");
  /* A program with a newer header: the fields this library knows are set, the rest zeroed. */
  memset(bigger, 0xff, sizeof bigger);
  CHECK_FAILS(hm_synthesis_params_init((hm_synthesis_params*)(void*)bigger, sizeof bigger),
              HM_ERROR_UNSUPPORTED, "newer than this library");
  CHECK(bigger[sizeof bigger - 1] == 0);
}

/* ---- Helpers on real data ---------------------------------------------------------------- */

struct ThreadJob {
  const hm_database* db;
  const char* audio;
  hm_motion* motion;
  hm_status status;
};

static void* SynthesizeInThread(void* arg) {
  struct ThreadJob* job = arg;
  job->status = hm_synthesize_file(job->db, job->audio, NULL, &job->motion);
  return NULL;
}

static void TestDatabase(hm_database* db, const char* audio) {
  char* json = NULL;
  hm_database* none = NULL;
  CHECK(hm_database_take_count(db) > 0 && hm_database_segment_count(db) > 0);
  CHECK(hm_database_phrase_count(db) > 0 && strstr(hm_database_path(db), ".hmdb") != NULL);
  CHECK_OK(hm_database_info_json(db, &json));
  CHECK(json != NULL && strstr(json, "\"takes\"") != NULL);
  hm_free(json);
  CHECK_FAILS(hm_database_open(Path(g_tmp, "missing.hmdb"), &none), HM_ERROR_NOT_FOUND,
              "missing.hmdb");
  CHECK_FAILS(hm_database_open(audio, &none), HM_ERROR_FORMAT, audio);
  CHECK(none == NULL);
}

static void TestSynthesisMatchesCli(const hm_database* db, const char* audio) {
  hm_motion* motion = NULL;
  unsigned char* bytes = NULL;
  size_t size = 0, n = 0;
  char* explanation = NULL;
  char args[2048];
  /* The database named as the library opened it: the explanation records its path. */
  snprintf(args, sizeof args, "synth '%s' --db '%s' -o '%s' --explain '%s'", audio,
           hm_database_path(db), Path(g_tmp, "cli.json"), Path(g_tmp, "cli.explain.json"));
  CHECK(RunCli(args) == 0);
  CHECK_OK(hm_synthesize_file(db, audio, NULL, &motion));
  if (motion == NULL) return;
  n = hm_motion_frame_count(motion);
  CHECK(n == 300); /* round(10.0078 s * 30 fps) */
  CHECK(hm_motion_fps(motion) == 30.0 && hm_motion_start_time_s(motion) == 0.0);
  CHECK(hm_motion_translation_m(motion) != NULL && hm_motion_valid(motion) == NULL);
  CHECK(hm_motion_times(motion)[n - 1] == (double)(n - 1) / 30.0);
  /* Translations are placed on the neck as written files hold them. */
  CHECK(fabs(hm_motion_translation_m(motion)[1] - HM_NECK_OFFSET_M) < 0.05);
  CHECK_OK(hm_motion_encode(motion, HM_FORMAT_JSON, NULL, &bytes, &size));
  CHECK(SameAsFile(Path(g_tmp, "cli.json"), bytes, size));
  hm_free(bytes);
  CHECK_OK(hm_motion_explanation_json(motion, &explanation));
  if (explanation != NULL) {
    CHECK(SameAsFile(Path(g_tmp, "cli.explain.json"), (const unsigned char*)explanation,
                     strlen(explanation)));
  }
  hm_free(explanation);
  hm_motion_free(motion);
}

static void TestSamples(const hm_database* db, const char* audio, const hm_motion* reference) {
  size_t frames = 0, i = 0;
  double rate = 0;
  float* mono = Decode(audio, &frames, &rate);
  float* stereo = NULL;
  hm_motion* motion = NULL;
  CHECK(mono != NULL);
  if (mono == NULL) return;
  CHECK_OK(hm_synthesize_samples(db, mono, frames, 1, rate, NULL, &motion));
  CHECK(motion != NULL && SameMotion(motion, reference));
  hm_motion_free(motion);
  motion = NULL;
  /* Two equal channels mix to the same mono signal. */
  stereo = malloc(2 * frames * sizeof(float));
  for (i = 0; stereo != NULL && i < frames; ++i) stereo[2 * i] = stereo[2 * i + 1] = mono[i];
  CHECK_OK(hm_synthesize_samples(db, stereo, frames, 2, rate, NULL, &motion));
  CHECK(motion != NULL && SameMotion(motion, reference));
  hm_motion_free(motion);
  motion = NULL;
  free(stereo);

  mono[1234] = NAN;
  CHECK_FAILS(hm_synthesize_samples(db, mono, frames, 1, rate, NULL, &motion), HM_ERROR_DATA,
              "sample 1234");
  mono[1234] = INFINITY;
  CHECK_FAILS(hm_pitch_track_samples(mono, frames, 1, rate, NULL, NULL), HM_ERROR_INVALID_ARGUMENT,
              "out is NULL");
  CHECK_FAILS(hm_synthesize_samples(db, mono, frames, 1, rate, NULL, &motion), HM_ERROR_DATA,
              "not a finite number");
  mono[1234] = 0.0f;
  CHECK_FAILS(hm_synthesize_samples(db, mono, frames, 0, rate, NULL, &motion),
              HM_ERROR_INVALID_ARGUMENT, "channels");
  CHECK_FAILS(hm_synthesize_samples(db, mono, frames, 1, 0.0, NULL, &motion),
              HM_ERROR_INVALID_ARGUMENT, "sample rate");
  CHECK_FAILS(hm_synthesize_samples(db, mono, frames, 1, NAN, NULL, &motion),
              HM_ERROR_INVALID_ARGUMENT, "sample rate");
  CHECK_FAILS(hm_synthesize_samples(db, mono, 0, 1, rate, NULL, &motion), HM_ERROR_DATA,
              "no audio samples");
  CHECK_FAILS(hm_synthesize_samples(db, mono, 100, 1, rate, NULL, &motion), HM_ERROR_DATA,
              "at least");
  CHECK_FAILS(hm_synthesize_samples(db, NULL, 100, 1, rate, NULL, &motion),
              HM_ERROR_INVALID_ARGUMENT, "samples is NULL");
  CHECK(motion == NULL);
  free(mono);
}

static void TestParams(const hm_database* db, const char* audio, const hm_motion* reference) {
  hm_synthesis_params p = hm_synthesis_params_default();
  hm_motion* motion = NULL;
  const char* names[2] = {"path.repeat_penalty", "no.such_param"};
  double values[2] = {3.0, 1.0};
  size_t i = 0, n = 0;
  p.fps = 60.0;
  p.seed = 7;
  CHECK_OK(hm_synthesize_file(db, audio, &p, &motion));
  CHECK(hm_motion_frame_count(motion) == 600);
  hm_motion_free(motion);
  motion = NULL;

  p = hm_synthesis_params_default();
  p.still = 1;
  p.translation = 0;
  p.tunable_names = names;
  p.tunable_values = values;
  p.tunable_count = 1;
  CHECK_OK(hm_synthesize_file(db, audio, &p, &motion));
  n = hm_motion_frame_count(motion);
  CHECK(n == hm_motion_frame_count(reference) && hm_motion_translation_m(motion) == NULL);
  for (i = 0; motion != NULL && i < n; ++i) CHECK(hm_motion_quaternions(motion)[4 * i] == 1.0);
  hm_motion_free(motion);
  motion = NULL;

  p.tunable_count = 2;
  CHECK_FAILS(hm_synthesize_file(db, audio, &p, &motion), HM_ERROR_INVALID_ARGUMENT,
              "no.such_param");
  p = hm_synthesis_params_default();
  p.fps = 0.5;
  CHECK_FAILS(hm_synthesize_file(db, audio, &p, &motion), HM_ERROR_INVALID_ARGUMENT, "output.fps");
  p = hm_synthesis_params_default();
  p.intensity = NAN;
  CHECK_FAILS(hm_synthesize_file(db, audio, &p, &motion), HM_ERROR_INVALID_ARGUMENT,
              "output.intensity");
  p = hm_synthesis_params_default();
  p.struct_size = 8;
  CHECK_FAILS(hm_synthesize_file(db, audio, &p, &motion), HM_ERROR_INVALID_ARGUMENT, "struct_size");
  CHECK_FAILS(hm_synthesize_file(db, Path(g_tmp, "missing.wav"), NULL, &motion), HM_ERROR_NOT_FOUND,
              "missing.wav");
  CHECK(motion == NULL);
}

static void TestThreads(const hm_database* db, const char* audio, const hm_motion* reference) {
  struct ThreadJob jobs[3];
  pthread_t threads[3];
  int i = 0;
  for (i = 0; i < 3; ++i) {
    jobs[i].db = db;
    jobs[i].audio = audio;
    jobs[i].motion = NULL;
    jobs[i].status = HM_ERROR_INTERNAL;
    CHECK(pthread_create(&threads[i], NULL, SynthesizeInThread, &jobs[i]) == 0);
  }
  for (i = 0; i < 3; ++i) {
    CHECK(pthread_join(threads[i], NULL) == 0);
    CHECK(jobs[i].status == HM_OK && SameMotion(jobs[i].motion, reference));
    hm_motion_free(jobs[i].motion);
  }
}

static void TestExportFormats(const hm_motion* motion) {
  const char* names[5] = {"m.csv", "m.bvh", "m.json", "m.gltf", "m.glb"};
  const hm_format formats[5] = {HM_FORMAT_CSV, HM_FORMAT_BVH, HM_FORMAT_JSON, HM_FORMAT_GLTF,
                                HM_FORMAT_GLB};
  const double tolerance[5] = {0.0, 1e-6, 0.0, 1e-6, 1e-6};
  hm_export_options o = hm_export_options_default();
  hm_motion* back = NULL;
  unsigned char* bytes = NULL;
  size_t size = 0, n = hm_motion_frame_count(motion), i = 0;
  int f = 0;
  for (f = 0; f < 5; ++f) {
    const char* path = Path(g_tmp, names[f]);
    double worst = 0.0;
    CHECK_OK(hm_motion_write(motion, path, HM_FORMAT_AUTO, NULL));
    CHECK_OK(hm_motion_encode(motion, formats[f], NULL, &bytes, &size));
    CHECK(SameAsFile(path, bytes, size));
    hm_free(bytes);
    CHECK_OK(hm_import_motion(path, NULL, &back));
    if (back == NULL) continue;
    CHECK(hm_motion_frame_count(back) == n);
    for (i = 0; i < 4 * n && hm_motion_frame_count(back) == n; ++i) {
      double d = fabs(hm_motion_quaternions(back)[i] - hm_motion_quaternions(motion)[i]);
      worst = d > worst ? d : worst;
    }
    if (worst > tolerance[f]) fprintf(stderr, "  %s: quaternions differ by %g\n", names[f], worst);
    CHECK(worst <= tolerance[f]);
    hm_motion_free(back);
    back = NULL;
  }
  /* Options: the Euler order of the BVH channels, names; bad ones are refused. */
  o.rotation_order = HM_ROTATION_ZXY;
  o.joint_name = "Head";
  o.parent_name = "Neck";
  CHECK_OK(hm_motion_write(motion, Path(g_tmp, "zxy.bvh"), HM_FORMAT_AUTO, &o));
  {
    size_t text_size = 0;
    char* text = ReadAll(Path(g_tmp, "zxy.bvh"), &text_size);
    CHECK(text != NULL && strstr(text, "ROOT Neck") != NULL && strstr(text, "JOINT Head") != NULL);
    CHECK(text != NULL && strstr(text, "Zrotation Xrotation Yrotation") != NULL);
    free(text);
  }
  o.rotation_order = (hm_rotation_order)99;
  CHECK_FAILS(hm_motion_write(motion, Path(g_tmp, "bad.bvh"), HM_FORMAT_AUTO, &o),
              HM_ERROR_INVALID_ARGUMENT, "rotation_order");
  o = hm_export_options_default();
  o.joint_name = "";
  CHECK_FAILS(hm_motion_write(motion, Path(g_tmp, "bad.bvh"), HM_FORMAT_AUTO, &o),
              HM_ERROR_INVALID_ARGUMENT, "");
  CHECK(!Exists(Path(g_tmp, "bad.bvh")));
  CHECK_FAILS(hm_motion_write(motion, Path(g_tmp, "m.txt"), HM_FORMAT_AUTO, NULL),
              HM_ERROR_INVALID_ARGUMENT, ".bvh");
  CHECK_FAILS(hm_motion_write(motion, Path(g_tmp, "no/such/folder/m.csv"), HM_FORMAT_AUTO, NULL),
              HM_ERROR_IO, "m.csv");
  CHECK_FAILS(hm_motion_encode(motion, HM_FORMAT_AUTO, NULL, &bytes, &size),
              HM_ERROR_INVALID_ARGUMENT, "name the format");
  CHECK_FAILS(hm_motion_write(motion, Path(g_tmp, "m.csv"), (hm_format)42, NULL),
              HM_ERROR_INVALID_ARGUMENT, "hm_format");
}

static void TestMotionFromArrays(void) {
  const double q[8] = {1, 0, 0, 0, 0.8, 0.6, 0, 0};
  const double t[6] = {0, 0.1, 0, 0.01, 0.1, 0};
  const uint8_t valid[2] = {1, 0};
  const double not_unit[4] = {1, 1, 0, 0};
  hm_motion* m = NULL;
  hm_motion* back = NULL;
  char* text = NULL;
  CHECK_OK(hm_motion_create(2, 25.0, 1.5, q, t, valid, &m));
  CHECK(hm_motion_frame_count(m) == 2 && hm_motion_times(m)[1] == 1.5 + 1.0 / 25.0);
  CHECK(hm_motion_valid(m) != NULL && hm_motion_valid(m)[1] == 0);
  CHECK(fabs(hm_motion_euler_deg(m)[4] - 73.7397952917) < 1e-6); /* pitch of frame 1 */
  CHECK_OK(hm_motion_write(m, Path(g_tmp, "arrays.json"), HM_FORMAT_AUTO, NULL));
  CHECK_OK(hm_import_motion(Path(g_tmp, "arrays.json"), NULL, &back));
  CHECK(back != NULL && SameMotion(m, back) && hm_motion_valid(back)[1] == 0);
  CHECK_FAILS(hm_motion_write(m, Path(g_tmp, "gap.bvh"), HM_FORMAT_AUTO, NULL), HM_ERROR_DATA,
              "gap");
  CHECK(hm_motion_warning_count(m) == 0);
  CHECK_FAILS(hm_motion_explanation_json(m, &text), HM_ERROR_INVALID_ARGUMENT, "not synthesised");
  CHECK(text == NULL);
  hm_motion_free(back);
  hm_motion_free(m);
  m = NULL;
  CHECK_FAILS(hm_motion_create(1, 30.0, 0.0, not_unit, NULL, NULL, &m), HM_ERROR_DATA, "unit");
  CHECK_FAILS(hm_motion_create(0, 30.0, 0.0, q, NULL, NULL, &m), HM_ERROR_INVALID_ARGUMENT,
              "at least one frame");
  CHECK_FAILS(hm_motion_create(1, -1.0, 0.0, q, NULL, NULL, &m), HM_ERROR_INVALID_ARGUMENT, "fps");
  CHECK(m == NULL);
}

static void TestImport(const char* shared) {
  char bvh[512], manifest[512], args[2048];
  hm_import_options o = hm_import_options_default();
  hm_motion* motion = NULL;
  unsigned char* bytes = NULL;
  size_t size = 0;
  snprintf(bvh, sizeof bvh, "%s/corpus/beat/2_scott_0_1_1.bvh", shared);
  snprintf(manifest, sizeof manifest, "%s/corpus/manifest.json", shared);
  snprintf(args, sizeof args,
           "import '%s' --reference Spine3 --head Head --frame-time 0.0666666666666667 -o '%s'",
           bvh, Path(g_tmp, "cli_import.csv"));
  CHECK(RunCli(args) == 0);
  o.reference = "Spine3";
  o.head = "Head";
  o.frame_time_s = 0.0666666666666667;
  CHECK_OK(hm_import_motion(bvh, &o, &motion));
  CHECK_OK(hm_motion_encode(motion, HM_FORMAT_CSV, NULL, &bytes, &size));
  CHECK(SameAsFile(Path(g_tmp, "cli_import.csv"), bytes, size));
  hm_free(bytes);
  hm_motion_free(motion);
  motion = NULL;

  snprintf(args, sizeof args, "import '%s' --take styletalk-feifeili-clip1 -o '%s'", manifest,
           Path(g_tmp, "cli_take.csv"));
  CHECK(RunCli(args) == 0);
  o = hm_import_options_default();
  o.take = "styletalk-feifeili-clip1";
  CHECK_OK(hm_import_motion(manifest, &o, &motion));
  CHECK_OK(hm_motion_encode(motion, HM_FORMAT_CSV, NULL, &bytes, &size));
  CHECK(SameAsFile(Path(g_tmp, "cli_take.csv"), bytes, size));
  hm_free(bytes);
  hm_motion_free(motion);
  motion = NULL;

  CHECK_FAILS(hm_import_motion(manifest, NULL, &motion), HM_ERROR_INVALID_ARGUMENT,
              "is a corpus manifest");
  o.take = "no-such-take";
  CHECK_FAILS(hm_import_motion(manifest, &o, &motion), HM_ERROR_NOT_FOUND, "no-such-take");
  o = hm_import_options_default();
  o.format = "mp4";
  CHECK_FAILS(hm_import_motion(bvh, &o, &motion), HM_ERROR_INVALID_ARGUMENT, "mp4");
  o = hm_import_options_default();
  o.head = "NoSuchJoint";
  CHECK_FAILS(hm_import_motion(bvh, &o, &motion), HM_ERROR_NOT_FOUND, "NoSuchJoint");
  o = hm_import_options_default();
  o.fps = -3.0;
  CHECK_FAILS(hm_import_motion(bvh, &o, &motion), HM_ERROR_INVALID_ARGUMENT, "fps");
  o = hm_import_options_default();
  o.markers = NULL;
  o.marker_count = 2;
  CHECK_FAILS(hm_import_motion(bvh, &o, &motion), HM_ERROR_INVALID_ARGUMENT, "markers");
  CHECK_FAILS(hm_import_motion(Path(g_tmp, "none.bvh"), NULL, &motion), HM_ERROR_NOT_FOUND,
              "none.bvh");
  CHECK(motion == NULL);
}

static void TestStream(hm_database* db, const char* audio) {
  hm_stream_params sp = hm_stream_params_default();
  hm_stream* stream = NULL;
  hm_motion* motion = NULL;
  hm_pose poses[7];
  hm_pose* all = NULL;
  size_t frames = 0, offset = 0, got = 0, total = 0, chunk = 1, i = 0;
  double rate = 0;
  float* samples = Decode(audio, &frames, &rate);
  float bad[3] = {0.0f, NAN, 0.0f};
  unsigned char* bytes = NULL;
  size_t size = 0;
  char args[2048];
  CHECK(samples != NULL);
  if (samples == NULL) return;
  snprintf(args, sizeof args, "live '%s' -o '%s' -q", audio, Path(g_tmp, "cli_live.json"));
  CHECK(RunCli(args) == 0);
  sp.keep = 1;
  CHECK_OK(hm_stream_create(db, rate, NULL, &sp, &stream));
  if (stream == NULL) {
    free(samples);
    return;
  }
  /* The stream keeps its own reference: the caller's database handle may go first. */
  hm_database_free(db);
  CHECK(hm_stream_lookahead_s(stream) > 0.05 && hm_stream_latency_s(stream) > 0.1);
  all = malloc(400 * sizeof(hm_pose));
  while (offset < frames) {
    size_t n = frames - offset < chunk ? frames - offset : chunk;
    CHECK_OK(hm_stream_push(stream, samples + offset, n, 1));
    if (offset == 40000) {
      CHECK_FAILS(hm_stream_push(stream, bad, 3, 1), HM_ERROR_DATA, "sample 40001");
    }
    offset += n;
    chunk = chunk * 3 + 1 > 7000 ? 1 : chunk * 3 + 1;
    do {
      CHECK_OK(hm_stream_pull(stream, poses, 7, &got));
      for (i = 0; i < got && total < 400; ++i) all[total++] = poses[i];
    } while (got == 7);
  }
  CHECK(total > 200); /* Poses became final while the audio was arriving. */
  CHECK_OK(hm_stream_finish(stream));
  CHECK_OK(hm_stream_finish(stream));
  CHECK(hm_stream_available(stream) > 0);
  do {
    CHECK_OK(hm_stream_pull(stream, poses, 7, &got));
    for (i = 0; i < got && total < 400; ++i) all[total++] = poses[i];
  } while (got > 0);
  CHECK(total == 300);
  for (i = 0; i < total; ++i) CHECK(all[i].frame == (int64_t)i);
  CHECK_FAILS(hm_stream_push(stream, samples, 10, 1), HM_ERROR_INVALID_ARGUMENT, "finished");
  CHECK_OK(hm_stream_motion(stream, &motion));
  if (motion != NULL) {
    CHECK(hm_motion_frame_count(motion) == total);
    for (i = 0; i < total && hm_motion_frame_count(motion) == total; ++i) {
      CHECK(memcmp(all[i].quaternion_wxyz, hm_motion_quaternions(motion) + 4 * i,
                   4 * sizeof(double)) == 0);
      CHECK(memcmp(all[i].translation_m, hm_motion_translation_m(motion) + 3 * i,
                   3 * sizeof(double)) == 0);
      CHECK(memcmp(all[i].euler_deg, hm_motion_euler_deg(motion) + 3 * i, 3 * sizeof(double)) == 0);
    }
    CHECK_OK(hm_motion_encode(motion, HM_FORMAT_JSON, NULL, &bytes, &size));
    CHECK(SameAsFile(Path(g_tmp, "cli_live.json"), bytes, size));
    hm_free(bytes);
  }
  hm_motion_free(motion);
  hm_stream_free(stream);
  free(all);
  free(samples);
}

static void TestStreamArguments(const hm_database* db) {
  hm_stream_params sp = hm_stream_params_default();
  hm_stream* stream = NULL;
  hm_motion* motion = NULL;
  float samples[16] = {0};
  size_t got = 0;
  sp.lookahead_s = 5.0;
  CHECK_FAILS(hm_stream_create(db, 16000, NULL, &sp, &stream), HM_ERROR_INVALID_ARGUMENT,
              "lookahead");
  CHECK_FAILS(hm_stream_create(db, 0.0, NULL, NULL, &stream), HM_ERROR_INVALID_ARGUMENT,
              "sample rate");
  CHECK_FAILS(hm_stream_create(db, 1000.0, NULL, NULL, &stream), HM_ERROR_DATA,
              "too low for a pitch ceiling");
  CHECK_OK(hm_stream_create(db, 16000, NULL, NULL, &stream));
  CHECK_FAILS(hm_stream_motion(stream, &motion), HM_ERROR_INVALID_ARGUMENT, "keep");
  CHECK_FAILS(hm_stream_finish(stream), HM_ERROR_DATA, "no audio");
  CHECK_FAILS(hm_stream_push(stream, samples, 5, 0), HM_ERROR_INVALID_ARGUMENT, "channels");
  CHECK_FAILS(hm_stream_push(stream, NULL, 5, 1), HM_ERROR_INVALID_ARGUMENT, "samples is NULL");
  CHECK_FAILS(hm_stream_pull(stream, NULL, 3, &got), HM_ERROR_INVALID_ARGUMENT, "poses is NULL");
  CHECK_OK(hm_stream_push(stream, samples, 8, 2));
  CHECK_OK(hm_stream_pull(stream, NULL, 0, &got));
  CHECK(got == 0 && motion == NULL);
  hm_stream_free(stream);
}

/* Mean yaw (degrees) of the poses of `audio` streamed in blocks of 1600 frames over
 * [from_s, to_s), with the cues pushed first: a JSON object and an OSC packet (NULL: none). */
static double StreamedMeanYaw(const hm_database* db, const char* audio, const char* cue_json,
                              const unsigned char* osc, size_t osc_size, double from_s,
                              double to_s) {
  hm_stream* stream = NULL;
  hm_pose poses[64];
  size_t frames = 0, offset = 0, got = 0, n = 0, pushed = 0;
  double rate = 0, sum = 0;
  float* samples = Decode(audio, &frames, &rate);
  CHECK_OK(hm_stream_create(db, rate, NULL, NULL, &stream));
  if (stream == NULL || samples == NULL) {
    free(samples);
    return NAN;
  }
  if (cue_json != NULL) CHECK_OK(hm_stream_cue(stream, cue_json));
  if (osc != NULL) {
    CHECK_OK(hm_stream_cue_osc(stream, osc, osc_size, &pushed));
    CHECK(pushed == 1);
  }
  for (;;) {
    size_t k = 0;
    if (offset < frames) {
      size_t block = frames - offset < 1600 ? frames - offset : 1600;
      CHECK_OK(hm_stream_push(stream, samples + offset, block, 1));
      offset += block;
    } else if (!hm_stream_available(stream)) {
      break;
    }
    if (offset >= frames) CHECK_OK(hm_stream_finish(stream));
    do {
      CHECK_OK(hm_stream_pull(stream, poses, 64, &got));
      for (k = 0; k < got; ++k) {
        if (poses[k].time_s >= from_s && poses[k].time_s < to_s) {
          sum += poses[k].euler_deg[0];
          ++n;
        }
      }
    } while (got == 64);
  }
  hm_stream_free(stream);
  free(samples);
  return n > 0 ? sum / (double)n : NAN;
}

/* Cues pushed into a stream: as a JSON object and as an OSC packet (hm_stream_cue,
 * hm_stream_cue_osc); bad ones refused with the stream going on. */
static void TestStreamCues(const hm_database* db, const char* audio) {
  /* /headmotion/cue/look_at/at 3.0 -25 0, OSC 1.0 (big-endian float32). */
  static const unsigned char look[] = {
      '/', 'h', 'e', 'a', 'd', 'm', 'o', 't', 'i', 'o', 'n', '/', 'c', 'u', 'e', '/', 'l',
      'o', 'o', 'k', '_', 'a', 't', '/', 'a', 't', 0,   0,   ',', 'f', 'f', 'f', 0,   0,
      0,   0,   0x40, 0x40, 0,  0,   0xc1, 0xc8, 0,  0,   0,   0,   0,   0};
  static const unsigned char nod[] = {'/', 'h', 'e', 'a', 'd', 'm', 'o', 't', 'i', 'o', 'n', '/',
                                      'c', 'u', 'e', '/', 'n', 'o', 'd', 0,   ',', 0,   0,   0};
  hm_stream* stream = NULL;
  size_t pushed = 7;
  double plain = 0, json = 0, osc = 0;
  CHECK_FAILS(hm_stream_cue(NULL, "{}"), HM_ERROR_INVALID_ARGUMENT, "stream is NULL");
  CHECK_FAILS(hm_stream_cue_osc(NULL, nod, sizeof nod, NULL), HM_ERROR_INVALID_ARGUMENT,
              "stream is NULL");
  CHECK_OK(hm_stream_create(db, 16000, NULL, NULL, &stream));
  if (stream == NULL) return;
  CHECK_FAILS(hm_stream_cue(stream, NULL), HM_ERROR_INVALID_ARGUMENT, "cue_json is NULL");
  CHECK_FAILS(hm_stream_cue(stream, "{\"time_s\": 1, \"kind\": \"blink\"}"), HM_ERROR_DATA,
              "unknown kind 'blink'");
  CHECK_OK(hm_stream_cue(stream, "{\"time_s\": 1, \"kind\": \"nod\"}"));
  CHECK_FAILS(hm_stream_cue(stream, "{\"time_s\": 1.2, \"kind\": \"shake\"}"), HM_ERROR_DATA,
              "overlaps");
  CHECK_FAILS(hm_stream_cue_osc(stream, "abc", 3, &pushed), HM_ERROR_DATA, "not an OSC packet");
  CHECK(pushed == 0);
  CHECK_FAILS(hm_stream_cue_osc(stream, NULL, 4, &pushed), HM_ERROR_INVALID_ARGUMENT,
              "packet is NULL");
  CHECK_OK(hm_stream_cue_osc(stream, nod, sizeof nod, &pushed)); /* now: 0 s, after the nod */
  CHECK(pushed == 1);
  hm_stream_free(stream);
  /* The same turn asked for both ways moves the head the same. */
  plain = StreamedMeanYaw(db, audio, NULL, NULL, 0, 4.0, 8.0);
  json = StreamedMeanYaw(db, audio,
                         "{\"time_s\": 3, \"kind\": \"look_at\", \"yaw_deg\": -25, "
                         "\"pitch_deg\": 0}",
                         NULL, 0, 4.0, 8.0);
  osc = StreamedMeanYaw(db, audio, NULL, look, sizeof look, 4.0, 8.0);
  CHECK(fabs(json - plain + 25.0) < 3.0);
  CHECK(json == osc);
}

static void TestPitch(const char* audio) {
  hm_pitch_params p = hm_pitch_params_default();
  hm_pitch* file = NULL;
  hm_pitch* samples = NULL;
  size_t frames = 0, n = 0;
  double rate = 0;
  float* mono = Decode(audio, &frames, &rate);
  char args[2048];
  snprintf(args, sizeof args, "pitch '%s' -o '%s'", audio, Path(g_tmp, "cli_pitch.csv"));
  CHECK(RunCli(args) == 0);
  snprintf(args, sizeof args, "pitch '%s' -o '%s' --format json --single-pass --floor 100", audio,
           Path(g_tmp, "cli_pitch.json"));
  CHECK(RunCli(args) == 0);
  CHECK_OK(hm_pitch_track_file(audio, NULL, &file));
  n = hm_pitch_frame_count(file);
  CHECK(n > 1000 && hm_pitch_search_floor_hz(file) >= 75.0);
  CHECK(hm_pitch_search_ceiling_hz(file) <= 600.0);
  CHECK_OK(hm_pitch_write(file, Path(g_tmp, "pitch.csv"), HM_PITCH_FORMAT_AUTO));
  {
    size_t a = 0;
    char* mine = ReadAll(Path(g_tmp, "pitch.csv"), &a);
    CHECK(mine != NULL && SameAsFile(Path(g_tmp, "cli_pitch.csv"), (unsigned char*)mine, a));
    free(mine);
  }
  CHECK(mono != NULL);
  if (mono != NULL) {
    CHECK_OK(hm_pitch_track_samples(mono, frames, 1, rate, NULL, &samples));
    CHECK(hm_pitch_frame_count(samples) == n &&
          SameArrays(hm_pitch_f0_hz(samples), hm_pitch_f0_hz(file), n) &&
          SameArrays(hm_pitch_times(samples), hm_pitch_times(file), n) &&
          SameArrays(hm_pitch_strength(samples), hm_pitch_strength(file), n) &&
          SameArrays(hm_pitch_intensity_db(samples), hm_pitch_intensity_db(file), n));
  }
  hm_pitch_free(samples);
  hm_pitch_free(file);
  file = NULL;
  p.single_pass = 1;
  p.floor_hz = 100.0;
  CHECK_OK(hm_pitch_track_file(audio, &p, &file));
  CHECK_OK(hm_pitch_write(file, Path(g_tmp, "pitch.json"), HM_PITCH_FORMAT_JSON));
  {
    size_t a = 0;
    char* mine = ReadAll(Path(g_tmp, "pitch.json"), &a);
    CHECK(mine != NULL && SameAsFile(Path(g_tmp, "cli_pitch.json"), (unsigned char*)mine, a));
    free(mine);
  }
  CHECK_OK(hm_pitch_write(file, Path(g_tmp, "pitch.PitchTier"), HM_PITCH_FORMAT_AUTO));
  CHECK_FAILS(hm_pitch_write(file, Path(g_tmp, "pitch.txt"), HM_PITCH_FORMAT_AUTO),
              HM_ERROR_INVALID_ARGUMENT, ".txt");
  CHECK_FAILS(hm_pitch_write(file, Path(g_tmp, "pitch.csv"), (hm_pitch_format)9),
              HM_ERROR_INVALID_ARGUMENT, "hm_pitch_format");
  hm_pitch_free(file);
  file = NULL;
  p = hm_pitch_params_default();
  p.floor_hz = 700.0;
  CHECK_FAILS(hm_pitch_track_file(audio, &p, &file), HM_ERROR_INVALID_ARGUMENT, "floor");
  CHECK_FAILS(hm_pitch_track_file(Path(g_tmp, "none.wav"), NULL, &file), HM_ERROR_NOT_FOUND,
              "none.wav");
  if (mono != NULL) {
    CHECK_FAILS(hm_pitch_track_samples(mono, frames, 1, 800.0, NULL, &file), HM_ERROR_DATA,
                "too low for a pitch ceiling");
  }
  CHECK(file == NULL);
  free(mono);
}

static void TestBuild(const char* shared) {
  const char* manifest = Path(g_tmp, "one_take.json");
  FILE* f = fopen(manifest, "w");
  hm_build_params p = hm_build_params_default();
  hm_database* memory = NULL;
  hm_database* file = NULL;
  hm_database* reopened = NULL;
  const char* exclude[1] = {"feifeili"};
  if (f == NULL) {
    CHECK(f != NULL);
    return;
  }
  fprintf(f,
          "{\"format\": \"headmotion-corpus\", \"version\": 1, \"takes\": [{\"id\": \"feifeili\", "
          "\"speaker\": \"feifeili\", \"audio\": \"%s/corpus/styletalk/feifeili_clip2_short.wav\", "
          "\"motion\": \"%s/corpus/styletalk/feifeili_clip2_short.mat\", \"motion_format\": "
          "\"3dmm-mat\", \"options\": {\"fps\": 30, \"variable\": \"coeff\", \"angle_columns\": "
          "[224, 227], \"translation_columns\": [254, 257]}}]}\n",
          shared, shared);
  fclose(f);
  CHECK_OK(hm_database_build(manifest, NULL, &memory));
  CHECK(hm_database_take_count(memory) == 2);
  CHECK(hm_database_path(memory) != NULL && strcmp(hm_database_path(memory), "") == 0);
  p.output_path = Path(g_tmp, "one_take.hmdb");
  p.mirror = 0;
  CHECK_OK(hm_database_build(manifest, &p, &file));
  CHECK(hm_database_take_count(file) == 1);
  CHECK_OK(hm_database_open(Path(g_tmp, "one_take.hmdb"), &reopened));
  CHECK(hm_database_segment_count(reopened) == hm_database_segment_count(file));
  CHECK(hm_database_segment_count(memory) == 2 * hm_database_segment_count(file));
  p.exclude = exclude;
  p.exclude_count = 1;
  p.output_path = NULL;
  hm_database_free(memory);
  memory = NULL;
  CHECK_FAILS(hm_database_build(manifest, &p, &memory), HM_ERROR_DATA, "");
  CHECK_FAILS(hm_database_build(Path(g_tmp, "none.json"), NULL, &memory), HM_ERROR_NOT_FOUND,
              "none.json");
  CHECK(memory == NULL);
  hm_database_free(reopened);
  hm_database_free(file);
}

int main(void) {
  const char* shared = HM_TEST_SHARED_DIR;
  char audio[512], manifest[512];
  hm_database* db = NULL;
  hm_motion* reference = NULL;
  snprintf(g_tmp, sizeof g_tmp, "/tmp/hm_c_api_test.XXXXXX");
  if (mkdtemp(g_tmp) == NULL) {
    perror("mkdtemp");
    return 1;
  }
  TestVersions();
  TestNullArguments();
  TestParamStructs();
  TestMotionFromArrays();

  snprintf(audio, sizeof audio, "%s/corpus/styletalk/feifeili_clip1.wav", shared);
  snprintf(manifest, sizeof manifest, "%s/corpus/manifest.json", shared);
  if (!Exists(audio) || !Exists(manifest)) {
    printf("c_api_test: %s is absent: the checks on real data are skipped\n", audio);
  } else if (hm_database_open_default(&db) != HM_OK) {
    fprintf(stderr, "c_api_test: no default database: %s\n", hm_last_error());
    ++g_failures;
  } else {
    TestDatabase(db, audio);
    TestSynthesisMatchesCli(db, audio);
    CHECK_OK(hm_synthesize_file(db, audio, NULL, &reference));
    if (reference != NULL) {
      TestSamples(db, audio, reference);
      TestParams(db, audio, reference);
      TestThreads(db, audio, reference);
      TestExportFormats(reference);
    }
    hm_motion_free(reference);
    TestImport(shared);
    TestPitch(audio);
    TestBuild(shared);
    TestStreamArguments(db);
    TestStreamCues(db, audio);
    TestStream(db, audio); /* Frees db. */
  }
  {
    char command[512];
    snprintf(command, sizeof command, "rm -rf '%s'", g_tmp);
    if (system(command) != 0) fprintf(stderr, "c_api_test: could not remove %s\n", g_tmp);
  }
  if (g_failures > 0) {
    fprintf(stderr, "c_api_test: %d checks failed\n", g_failures);
    return 1;
  }
  printf("c_api_test: all checks passed\n");
  return 0;
}
