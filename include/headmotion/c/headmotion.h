/* headmotion C API: natural head motion from speech audio, for programs that load native
 * libraries (game engines through P/Invoke or FFI, Rust, C#, Python ctypes, plain C).
 *
 * One header, C11 (also valid C++), over libheadmotion_c.so (pkg-config: headmotion-c; CMake:
 * find_package(headmotion) and headmotion::headmotion_c). The library gives what the
 * `headmotion` command line gives for the same input, bit for bit: the same library calls
 * with the same parameters. docs/embedding.md has the full guide.
 *
 *   hm_database* db = NULL;
 *   hm_motion* motion = NULL;
 *   hm_synthesis_params params = hm_synthesis_params_default();
 *   params.fps = 60.0;
 *   if (hm_database_open_default(&db) != HM_OK ||
 *       hm_synthesize_file(db, "speech.wav", &params, &motion) != HM_OK) {
 *     fprintf(stderr, "%s\n", hm_last_error());     // "speech.wav: ... : why"
 *   } else {
 *     size_t n = hm_motion_frame_count(motion);
 *     const double* q = hm_motion_quaternions(motion);   // w, x, y, z per frame
 *     hm_motion_write(motion, "speech.bvh", HM_FORMAT_AUTO, NULL);
 *   }
 *   hm_motion_free(motion);
 *   hm_database_free(db);
 *
 * Conventions
 * - Every function that can fail returns an hm_status; HM_OK is 0. On failure it also sets the
 *   calling thread's error message (hm_last_error: "FILE: LOCATION: REASON", the parts that
 *   apply); on success the message is empty. Out-parameters are written only on success.
 * - Objects are opaque handles created by hm_*_open / hm_*_create / hm_synthesize_* and freed by
 *   the matching hm_*_free (NULL is accepted and ignored). Pointers returned by accessors stay
 *   valid, unchanged, until the handle is freed. Strings and byte buffers the library allocates
 *   for the caller (char** / unsigned char** out-parameters) are freed with hm_free.
 * - A NULL handle or a NULL pointer where one is required gives HM_ERROR_INVALID_ARGUMENT
 *   (accessors return 0 or NULL). No C++ exception crosses the interface.
 * - Parameter structs start with struct_size; initialise them with hm_*_default() (or
 *   hm_*_init(&p, sizeof p) from languages without inline functions), then change fields. A
 *   NULL parameter pointer means the defaults. A library newer than the header reads only the
 *   fields the caller's struct_size covers.
 * - Thread safety: databases, motions and pitch tracks are immutable once created; any number of
 *   threads may use one at the same time (for example several threads synthesising with one
 *   database). A stream is used by one thread at a time. The error message is per thread.
 * - Units: seconds, Hz, metres, degrees. The canonical head frame is right-handed, +Y up, the
 *   face looking along +Z, +X to the subject's left; yaw about Y, pitch about X (positive nods
 *   down), roll about Z; R = Ry(yaw) Rx(pitch) Rz(roll). Translations are the head's position
 *   relative to its parent (neck) joint as the written files hold it: synthesised motion is
 *   its offset from the neutral position plus the neck's rest offset HM_NECK_OFFSET_M along +Y.
 * - Audio samples are 32-bit floats at full scale 1, `channels` interleaved per frame and mixed
 *   to mono as a decoded file is (the mean of the channels); a sample that is not finite is an
 *   error (HM_ERROR_DATA). Audio files: anything libsndfile reads (WAV, FLAC, Ogg, MP3, ...).
 */
#ifndef HEADMOTION_C_HEADMOTION_H_
#define HEADMOTION_C_HEADMOTION_H_

#include <stddef.h>
#include <stdint.h>

/* The ABI version: the library's SONAME is libheadmotion_c.so.HM_ABI_VERSION and changes only
 * when a program built against an older header could break. hm_abi_version() gives the loaded
 * library's. */
#define HM_ABI_VERSION 1

/* The rest offset of the head joint above its parent (metres, +Y) that synthesised
 * translations carry (subtract it from y for the offset from the neutral position). */
#define HM_NECK_OFFSET_M 0.10

#if defined(__GNUC__)
#define HM_API __attribute__((visibility("default")))
#else
#define HM_API
#endif

/* The enums are int-sized in C; compiled as C++ they get int as their fixed underlying type,
 * so that any int a caller passes is a value of the type (the library checks it). */
#ifdef __cplusplus
#define HM_ENUM_BASE : int
#else
#define HM_ENUM_BASE
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Status, errors, versions ------------------------------------------------------------ */

typedef enum hm_status HM_ENUM_BASE {
  HM_OK = 0,
  HM_ERROR_INVALID_ARGUMENT = 1, /* A parameter out of its range, a NULL pointer, a bad name. */
  HM_ERROR_NOT_FOUND = 2,        /* A file, take, joint, marker or column that does not exist. */
  HM_ERROR_IO = 3,               /* The operating system refused a read or a write. */
  HM_ERROR_FORMAT = 4,           /* The content does not follow its format. */
  HM_ERROR_UNSUPPORTED = 5,      /* Valid content this version cannot handle. */
  HM_ERROR_CORRUPT = 6,          /* A checksum or consistency check failed. */
  HM_ERROR_DATA = 7,             /* Well-formed input whose values are unusable (NaN, silent). */
  HM_ERROR_INTERNAL = 8,         /* A library headmotion calls failed unexpectedly. */
  HM_ERROR_OUT_OF_MEMORY = 9
} hm_status;

/* The library's version, "MAJOR.MINOR.PATCH", and its parts. */
HM_API const char* hm_version(void);
HM_API int hm_version_major(void);
HM_API int hm_version_minor(void);
HM_API int hm_version_patch(void);
/* HM_ABI_VERSION of the loaded library; a program checks it equals the header's. */
HM_API int hm_abi_version(void);

/* The calling thread's message of its last failed call ("" after a success); valid until the
 * thread's next call into the library. */
HM_API const char* hm_last_error(void);
/* The status of the calling thread's last call that returns one. */
HM_API hm_status hm_last_error_code(void);
/* "ok", "invalid argument", "not found", "io", "format", "unsupported", "corrupt", "data",
 * "internal", "out of memory"; "unknown" for other values. */
HM_API const char* hm_status_name(hm_status status);

/* Frees a string or byte buffer the library allocated for the caller; NULL is ignored. */
HM_API void hm_free(void* memory);

/* ---- Databases ------------------------------------------------------------------------- */

/* A motion database (speech with captured head motion), immutable. */
typedef struct hm_database hm_database;

/* Opens and validates a database file (`headmotion db build` writes them). */
HM_API hm_status hm_database_open(const char* path, hm_database** out);
/* Opens the built-in database: $HEADMOTION_DB, else default.hmdb beside this library or in its
 * ../share/headmotion, else beside the executable. The error lists the places tried. */
HM_API hm_status hm_database_open_default(hm_database** out);

typedef struct hm_build_params {
  size_t struct_size;
  const char* output_path;    /* Write the database here (atomically); NULL: in memory only. */
  const char* const* exclude; /* Take ids to leave out, exclude_count of them. */
  size_t exclude_count;
  int mirror; /* Add mirrored copies of the takes (default 1). */
  int jobs;   /* Analysis threads, 0 = one per core (default). */
} hm_build_params;
HM_API hm_status hm_build_params_init(hm_build_params* params, size_t struct_size);
static inline hm_build_params hm_build_params_default(void) {
  hm_build_params p;
  hm_build_params_init(&p, sizeof p);
  return p;
}
/* Builds a database from a corpus manifest (`headmotion db build MANIFEST`). */
HM_API hm_status hm_database_build(const char* manifest_path, const hm_build_params* params,
                                   hm_database** out);
/* The database file's path ("" for one built in memory). */
HM_API const char* hm_database_path(const hm_database* db);
HM_API size_t hm_database_take_count(const hm_database* db);
HM_API size_t hm_database_phrase_count(const hm_database* db);
HM_API size_t hm_database_segment_count(const hm_database* db);
/* The summary `headmotion db info DB --json` prints, as a JSON document (free with hm_free). */
HM_API hm_status hm_database_info_json(const hm_database* db, char** json);
/* A stream may still use the database after this: it keeps its own reference. */
HM_API void hm_database_free(hm_database* db);

/* ---- Head motion ----------------------------------------------------------------------- */

/* A head-motion track at a constant frame rate, immutable. */
typedef struct hm_motion hm_motion;

HM_API size_t hm_motion_frame_count(const hm_motion* motion);
HM_API double hm_motion_fps(const hm_motion* motion);
/* Time of frame 0 (s); frame i lies at start + i / fps. */
HM_API double hm_motion_start_time_s(const hm_motion* motion);
/* Per-frame arrays, frame after frame; NULL for a NULL handle. */
HM_API const double* hm_motion_times(const hm_motion* motion);       /* 1 per frame (s) */
HM_API const double* hm_motion_quaternions(const hm_motion* motion); /* 4: w, x, y, z */
HM_API const double* hm_motion_euler_deg(const hm_motion* motion);   /* 3: yaw, pitch, roll */
/* 3 per frame (x, y, z, metres); NULL when the motion has no translation. */
HM_API const double* hm_motion_translation_m(const hm_motion* motion);
/* 1 per frame, 0 where the motion has no sample (a gap in a capture); NULL when every frame
 * has one (always for synthesised motion). Values of such frames may be NaN. */
HM_API const uint8_t* hm_motion_valid(const hm_motion* motion);
/* Warnings of the synthesis (e.g. no voiced speech) or notes of the import. */
HM_API size_t hm_motion_warning_count(const hm_motion* motion);
HM_API const char* hm_motion_warning(const hm_motion* motion, size_t index);
/* For synthesised motion: every input segment's chosen database segment and cost terms, the
 * document `headmotion synth --explain` writes (free with hm_free); HM_ERROR_INVALID_ARGUMENT
 * for motion that was not synthesised. */
HM_API hm_status hm_motion_explanation_json(const hm_motion* motion, char** json);

/* A motion from the caller's arrays (e.g. to write them in any format): `frames` unit
 * quaternions (w, x, y, z), optional translations (x, y, z, m) and validity (0 = gap). */
HM_API hm_status hm_motion_create(size_t frames, double fps, double start_time_s,
                                  const double* quaternions_wxyz, const double* translation_m,
                                  const uint8_t* valid, hm_motion** out);
HM_API void hm_motion_free(hm_motion* motion);

/* File formats the motion writers support (docs/formats/export.md). */
typedef enum hm_format HM_ENUM_BASE {
  HM_FORMAT_AUTO = 0, /* By the path's extension: .csv, .bvh, .json, .gltf, .glb. */
  HM_FORMAT_CSV = 1,  /* time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg[,tx_m,ty_m,tz_m] */
  HM_FORMAT_BVH = 2,  /* ROOT neck -> JOINT head */
  HM_FORMAT_JSON = 3, /* motion JSON (docs/formats/motion-json.md) */
  HM_FORMAT_GLTF = 4, /* glTF 2.0, buffer embedded */
  HM_FORMAT_GLB = 5   /* glTF 2.0 binary */
} hm_format;

typedef enum hm_rotation_order HM_ENUM_BASE {
  HM_ROTATION_YXZ = 0, /* yaw, pitch, roll: the canonical order (default) */
  HM_ROTATION_XYZ = 1,
  HM_ROTATION_XZY = 2,
  HM_ROTATION_YZX = 3,
  HM_ROTATION_ZXY = 4, /* the order most BVH tools write */
  HM_ROTATION_ZYX = 5
} hm_rotation_order;

/* The options of `headmotion synth|import -o`: the file's joint names, Euler order, units. */
typedef struct hm_export_options {
  size_t struct_size;
  int translation;                  /* Write the translation when the motion has one (default 1). */
  const char* joint_name;           /* Head joint / node (default "head"); NULL: the default. */
  const char* parent_name;          /* Its parent (default "neck"); NULL: the default. */
  const char* animation_name;       /* glTF scene and animation, JSON name ("head_motion"). */
  hm_rotation_order rotation_order; /* BVH channels and JSON Euler angles (default YXZ). */
  double head_length_m;             /* BVH End Site and glTF mesh size (default 0.25). */
  double bvh_metres_per_unit;       /* 0.01: BVH in centimetres (default), 1: metres. */
  int bvh_decimals;                 /* Digits after the point in BVH (default 6). */
  int gltf_mesh;                    /* A small head mesh in glTF so viewers show it (default 1). */
} hm_export_options;
HM_API hm_status hm_export_options_init(hm_export_options* options, size_t struct_size);
static inline hm_export_options hm_export_options_default(void) {
  hm_export_options o;
  hm_export_options_init(&o, sizeof o);
  return o;
}
/* Writes the motion atomically (a failure leaves no partial file). BVH and glTF refuse motion
 * with gaps; CSV and JSON keep them. */
HM_API hm_status hm_motion_write(const hm_motion* motion, const char* path, hm_format format,
                                 const hm_export_options* options);
/* The bytes hm_motion_write would write, in memory (format must not be HM_FORMAT_AUTO); free
 * *data with hm_free. */
HM_API hm_status hm_motion_encode(const hm_motion* motion, hm_format format,
                                  const hm_export_options* options, unsigned char** data,
                                  size_t* size);

/* ---- Synthesis ------------------------------------------------------------------------- */

/* The options of `headmotion synth` (docs/synthesis.md). */
typedef struct hm_synthesis_params {
  size_t struct_size;
  double fps;       /* Output frame rate, 1 to 1000 (default 30). */
  uint64_t seed;    /* 0: the best path (default); other values: other plausible motion. */
  double intensity; /* Scales the motion around the neutral pose, 0 to 10 (default 1). */
  int still;        /* Nonzero: a still head (default 0). */
  int translation;  /* Nonzero: synthesise head translation too (default 1). */
  /* Any tunable parameter by name ("path.repeat_penalty", "join.drift_time_s", ...; the list
   * is in docs/synthesis.md), tunable_count of them, applied in order. */
  const char* const* tunable_names;
  const double* tunable_values;
  size_t tunable_count;
} hm_synthesis_params;
HM_API hm_status hm_synthesis_params_init(hm_synthesis_params* params, size_t struct_size);
static inline hm_synthesis_params hm_synthesis_params_default(void) {
  hm_synthesis_params p;
  hm_synthesis_params_init(&p, sizeof p);
  return p;
}

/* Head motion for a recording (`headmotion synth AUDIO -o OUT` gives the same poses). A file of
 * any length; one over ten minutes is synthesised in parts cut in pauses. */
HM_API hm_status hm_synthesize_file(const hm_database* db, const char* audio_path,
                                    const hm_synthesis_params* params, hm_motion** out);
/* The same for samples in memory: `frames` frames of `channels` interleaved samples at
 * `sample_rate` Hz. A file's decoded samples give the file's motion. */
HM_API hm_status hm_synthesize_samples(const hm_database* db, const float* samples, size_t frames,
                                       int channels, double sample_rate,
                                       const hm_synthesis_params* params, hm_motion** out);

/* ---- Streaming synthesis --------------------------------------------------------------- */

/* Head motion for speech still arriving, with a fixed latency (docs/streaming.md). */
typedef struct hm_stream hm_stream;

typedef struct hm_stream_params {
  size_t struct_size;
  double lookahead_s; /* Audio a pose may wait for before it is final, 0 to 2 s (default 0.12). */
  int keep;           /* Keep every pose for hm_stream_motion (default 0). */
} hm_stream_params;
HM_API hm_status hm_stream_params_init(hm_stream_params* params, size_t struct_size);
static inline hm_stream_params hm_stream_params_default(void) {
  hm_stream_params p;
  hm_stream_params_init(&p, sizeof p);
  return p;
}

/* One output frame; frame k lies at k / fps on the audio's timeline. */
typedef struct hm_pose {
  int64_t frame;
  double time_s;
  double quaternion_wxyz[4];
  double euler_deg[3];     /* yaw, pitch, roll */
  double translation_m[3]; /* zeros when the stream has no translation */
} hm_pose;

/* The stream keeps its own reference to the database. */
HM_API hm_status hm_stream_create(const hm_database* db, double sample_rate,
                                  const hm_synthesis_params* params,
                                  const hm_stream_params* stream_params, hm_stream** out);
/* Adds `frames` frames of `channels` interleaved samples. A chunk holding a sample that is not
 * finite is refused whole (HM_ERROR_DATA) and the stream goes on. */
HM_API hm_status hm_stream_push(hm_stream* stream, const float* samples, size_t frames,
                                int channels);
/* A cue for the poses not final yet (docs/formats/cues.md): one JSON object as a line of
 * `headmotion live --cues` holds, e.g. {"time_s": 2.5, "kind": "nod", "strength": 1.5}, the
 * time on the audio's timeline. A cue for a moment already final is delayed to the next frame.
 * A bad object, a cue overlapping an earlier one or a gesture the database holds none of is
 * refused (HM_ERROR_DATA) and the stream goes on. */
HM_API hm_status hm_stream_cue(hm_stream* stream, const char* cue_json);
/* The cues of one OSC packet (a message or a bundle; the address space of
 * docs/formats/cues.md, "OSC"), as received from a socket: those without a time are for the
 * audio pushed so far. Sets *pushed (may be NULL) to the cues pushed. A packet that is not OSC
 * or holds a bad cue pushes none (HM_ERROR_DATA); a cue the stream refuses (as hm_stream_cue)
 * fails the call, the cues before it in the packet staying pushed. */
HM_API hm_status hm_stream_cue_osc(hm_stream* stream, const void* packet, size_t size,
                                   size_t* pushed);
/* Ends the audio: every remaining pose becomes final (round(duration * fps) in all). A push
 * after it fails; a second finish does nothing. */
HM_API hm_status hm_stream_finish(hm_stream* stream);
/* Poses that are final and not pulled yet. */
HM_API size_t hm_stream_available(const hm_stream* stream);
/* Copies up to `capacity` of the available poses, oldest first, into `poses` and sets *count;
 * the rest stay available. */
HM_API hm_status hm_stream_pull(hm_stream* stream, hm_pose* poses, size_t capacity, size_t* count);
/* The lookahead in effect and the algorithmic latency (lookahead plus the pitch tracker's
 * delay), in seconds. */
HM_API double hm_stream_lookahead_s(const hm_stream* stream);
HM_API double hm_stream_latency_s(const hm_stream* stream);
/* Every pose final so far as one motion, pulled or not (after hm_stream_finish, what
 * `headmotion live AUDIO -o OUT` writes); needs keep = 1. */
HM_API hm_status hm_stream_motion(const hm_stream* stream, hm_motion** out);
HM_API void hm_stream_free(hm_stream* stream);

/* ---- Pitch ----------------------------------------------------------------------------- */

/* A pitch (F0) track, immutable (docs/pitch.md). */
typedef struct hm_pitch hm_pitch;

/* The options of `headmotion pitch`; the defaults are Praat's (120 frames per second). */
typedef struct hm_pitch_params {
  size_t struct_size;
  double floor_hz;             /* default 75 */
  double ceiling_hz;           /* default 600 */
  double time_step_s;          /* default 1/120 */
  int max_candidates;          /* default 15 */
  double silence_threshold;    /* default 0.03 */
  double voicing_threshold;    /* default 0.45 */
  double octave_cost;          /* default 0.01 */
  double octave_jump_cost;     /* default 0.35 */
  double voiced_unvoiced_cost; /* default 0.14 */
  int single_pass;             /* Praat's single pass instead of the speaker's range (default 0). */
} hm_pitch_params;
HM_API hm_status hm_pitch_params_init(hm_pitch_params* params, size_t struct_size);
static inline hm_pitch_params hm_pitch_params_default(void) {
  hm_pitch_params p;
  hm_pitch_params_init(&p, sizeof p);
  return p;
}

HM_API hm_status hm_pitch_track_file(const char* audio_path, const hm_pitch_params* params,
                                     hm_pitch** out);
HM_API hm_status hm_pitch_track_samples(const float* samples, size_t frames, int channels,
                                        double sample_rate, const hm_pitch_params* params,
                                        hm_pitch** out);
HM_API size_t hm_pitch_frame_count(const hm_pitch* pitch);
HM_API const double* hm_pitch_times(const hm_pitch* pitch);        /* frame centres (s) */
HM_API const double* hm_pitch_f0_hz(const hm_pitch* pitch);        /* 0 when unvoiced */
HM_API const double* hm_pitch_strength(const hm_pitch* pitch);     /* autocorrelation strength */
HM_API const double* hm_pitch_intensity_db(const hm_pitch* pitch); /* full scale = 94 dB */
/* The range the final pass searched (the speaker's, within floor and ceiling). */
HM_API double hm_pitch_search_floor_hz(const hm_pitch* pitch);
HM_API double hm_pitch_search_ceiling_hz(const hm_pitch* pitch);

typedef enum hm_pitch_format HM_ENUM_BASE {
  HM_PITCH_FORMAT_AUTO = 0, /* By extension: .csv, .json, .PitchTier */
  HM_PITCH_FORMAT_CSV = 1,  /* time_s,f0_hz,strength,intensity_db */
  HM_PITCH_FORMAT_JSON = 2,
  HM_PITCH_FORMAT_PITCHTIER = 3 /* Praat's PitchTier text file */
} hm_pitch_format;
/* Writes the track atomically, as `headmotion pitch AUDIO -o PATH --format F` does. */
HM_API hm_status hm_pitch_write(const hm_pitch* pitch, const char* path, hm_pitch_format format);
HM_API void hm_pitch_free(hm_pitch* pitch);

/* ---- Importing captured motion ----------------------------------------------------------- */

/* The options of `headmotion import` (docs/formats/). */
typedef struct hm_import_options {
  size_t struct_size;
  /* "auto" (default, NULL too), "bvh", "c3d", "smplx-npz", "3dmm-mat", "arkit-csv",
   * "openface-csv", "head-track-csv", "motion-json", "gltf". */
  const char* format;
  const char* reference;      /* Joint the head is relative to, or "world"; NULL: nearest spine. */
  const char* head;           /* Head joint or glTF node; NULL: Head or the closest match. */
  const char* const* markers; /* C3D head markers, marker_count of them; none: detected. */
  size_t marker_count;
  double frame_time_s; /* > 0 replaces the file's frame time (BVH); 0: the file's. */
  double fps;          /* > 0 for files without a rate, or to override it; 0: the file's. */
  /* With a corpus manifest as the path: the take to import, with the manifest's options. */
  const char* take;
} hm_import_options;
HM_API hm_status hm_import_options_init(hm_import_options* options, size_t struct_size);
static inline hm_import_options hm_import_options_default(void) {
  hm_import_options o;
  hm_import_options_init(&o, sizeof o);
  return o;
}
/* Head motion from a capture file (BVH, C3D, SMPL-X .npz, 3DMM .mat, ARKit / OpenFace CSV) or
 * from a file headmotion wrote (CSV, JSON, glTF, GLB, BVH), in the canonical head frame. */
HM_API hm_status hm_import_motion(const char* path, const hm_import_options* options,
                                  hm_motion** out);

#ifdef __cplusplus
}
#endif

#endif /* HEADMOTION_C_HEADMOTION_H_ */
