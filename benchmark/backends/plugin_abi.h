/* The vo-bench shared-library plugin ABI, version 1. C only: a plugin written
 * in C, C++, Rust or anything with a C FFI implements it without vo-bench's
 * headers or types. docs/plugins.md describes it with a worked example.
 *
 * A plugin exports one symbol,
 *   const vo_bench_plugin* vo_bench_plugin_v1(uint32_t host_abi_version);
 * which returns its function table (static storage, never freed) or NULL when
 * it cannot serve a host of that ABI version. The host checks the table's
 * abi_version and struct_size before calling anything else.
 *
 * Calls on one handle come from one thread at a time; different handles may
 * be used from different threads at once. Strings passed in are valid for
 * the duration of the call only. A plugin runs inside the vo-bench process:
 * a crash in it takes vo-bench down (use the external-process protocol to
 * isolate untrusted or fragile code). */
#ifndef VO_BENCH_PLUGIN_ABI_H_
#define VO_BENCH_PLUGIN_ABI_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define VO_BENCH_PLUGIN_ABI_VERSION 1u
#define VO_BENCH_PLUGIN_ENTRY_V1 "vo_bench_plugin_v1"

/* Return codes of begin_sequence, process_frame and end_sequence. */
#define VO_BENCH_OK 0          /* out_pose holds T_(i-1,i) */
#define VO_BENCH_FIRST_FRAME 1 /* first frame of a sequence: no pose */
#define VO_BENCH_ERROR (-1)    /* failure; last_error(handle) says why */

/* translation_scale values. */
#define VO_BENCH_METRIC 0
#define VO_BENCH_UP_TO_SCALE 1

typedef struct vo_bench_handle vo_bench_handle; /* opaque, owned by the plugin */

/* What the plugin learns when a sequence begins. has_camera is 0 when the run
 * gives no intrinsics; fx..cy are then 0. */
typedef struct vo_bench_sequence_info {
  const char* sequence_id; /* UTF-8, NUL-terminated */
  int32_t width;
  int32_t height;
  double rate_hz; /* 0 when unknown */
  int32_t has_camera;
  double fx, fy, cx, cy; /* pixels, rectified pinhole */
} vo_bench_sequence_info;

/* One frame. `data` is NULL (and width = height = 0) when the host did not
 * decode the image; the plugin may read `image_path` itself. Pixels are 8-bit,
 * channels 1 (gray) or 3 (BGR), rows `stride` bytes apart. */
typedef struct vo_bench_frame {
  int64_t index; /* frame index in the sequence */
  int64_t t_ns;  /* nanoseconds */
  const char* image_path;
  int32_t width;
  int32_t height;
  int32_t channels;
  int32_t stride;
  const uint8_t* data;
} vo_bench_frame;

/* The function table. out_pose is the row-major 3x4 [R | t] of T_(i-1,i),
 * the pose of camera i in camera i-1 (OpenCV axes: x right, y down, z
 * forward); translation in metres (VO_BENCH_METRIC) or of any length
 * (VO_BENCH_UP_TO_SCALE). */
typedef struct vo_bench_plugin {
  uint32_t abi_version; /* VO_BENCH_PLUGIN_ABI_VERSION the plugin was built for */
  uint32_t struct_size; /* sizeof(vo_bench_plugin) */
  const char* name;
  int32_t translation_scale; /* VO_BENCH_METRIC or VO_BENCH_UP_TO_SCALE */
  /* config_json: the method's configuration, a JSON object (UTF-8), never NULL.
   * Returns NULL on failure after writing a NUL-terminated message of at most
   * error_size bytes into error. */
  vo_bench_handle* (*create)(const char* config_json, char* error, size_t error_size);
  void (*destroy)(vo_bench_handle* handle);
  int32_t (*begin_sequence)(vo_bench_handle* handle, const vo_bench_sequence_info* info);
  int32_t (*process_frame)(vo_bench_handle* handle, const vo_bench_frame* frame, double out_pose[12]);
  int32_t (*end_sequence)(vo_bench_handle* handle);
  /* The message of the last VO_BENCH_ERROR on this handle; valid until the next call on it. */
  const char* (*last_error)(vo_bench_handle* handle);
} vo_bench_plugin;

typedef const vo_bench_plugin* (*vo_bench_plugin_entry_v1)(uint32_t host_abi_version);

#ifdef __cplusplus
}
#endif

#endif /* VO_BENCH_PLUGIN_ABI_H_ */
