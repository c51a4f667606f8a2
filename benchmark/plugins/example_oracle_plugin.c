/* An example vo-bench plugin in plain C: the oracle noise model of
 * benchmark/backends/oracle_backend.h behind the C ABI of plugin_abi.h.
 *
 * A plugin never sees ground truth through the ABI. This one is a test
 * device: its configuration names a KITTI-format pose file (12 numbers a
 * line, T_world_cam of frame k on line k + 1) which it reads itself, so that
 * tests can check that the ABI carries the oracle's numbers unchanged.
 *
 * Configuration (a flat JSON object):
 *   {"gt_path": "/abs/poses.txt", "seed": 7, "rotation_sigma": 0.001,
 *    "translation_sigma": 0.01, "scale": 1.0, "yaw_drift": 0.0}
 *
 * Build switches used by the tests: EXAMPLE_PLUGIN_ABI_VERSION (default
 * VO_BENCH_PLUGIN_ABI_VERSION) fakes a plugin built for another ABI;
 * EXAMPLE_PLUGIN_NO_ENTRY builds a library without the entry symbol. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "benchmark/backends/plugin_abi.h"

#ifndef EXAMPLE_PLUGIN_ABI_VERSION
#define EXAMPLE_PLUGIN_ABI_VERSION VO_BENCH_PLUGIN_ABI_VERSION
#endif

struct vo_bench_handle {
  uint64_t seed;
  uint64_t sequence_seed; /* seed ^ FNV-1a-64(sequence id), set when a sequence begins */
  double rotation_sigma, translation_sigma, scale, yaw_drift;
  double* poses; /* 12 per frame */
  size_t num_poses;
  int64_t previous; /* index of the previous frame of this sequence, -1 at the start */
  char error[512];
};

/* ---- the portable PRNG and noise model (same arithmetic as oracle_backend.cc) ---- */

static uint64_t splitmix64_at(uint64_t seed, uint64_t counter) {
  uint64_t z = seed + (counter + 1u) * UINT64_C(0x9E3779B97F4A7C15);
  z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
  z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
  return z ^ (z >> 31);
}

static double uniform_at(uint64_t seed, uint64_t counter) {
  return ((double)(splitmix64_at(seed, counter) >> 12) + 0.5) * 0x1p-52;
}

static double normal_at(uint64_t seed, uint64_t k) {
  const double u1 = uniform_at(seed, 2u * k);
  const double u2 = uniform_at(seed, 2u * k + 1u);
  return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

static void mat_mul(double a[3][3], double b[3][3], double out[3][3]) {
  int r, c;
  for (r = 0; r < 3; ++r) {
    for (c = 0; c < 3; ++c) out[r][c] = a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c];
  }
}

static void rodrigues(const double w[3], double out[3][3]) {
  const double theta = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  double k[3], kx[3][3], kx2[3][3], s, v;
  int r, c;
  for (r = 0; r < 3; ++r) {
    for (c = 0; c < 3; ++c) out[r][c] = r == c ? 1.0 : 0.0;
  }
  if (theta == 0.0) return;
  k[0] = w[0] / theta;
  k[1] = w[1] / theta;
  k[2] = w[2] / theta;
  kx[0][0] = 0.0;   kx[0][1] = -k[2]; kx[0][2] = k[1];
  kx[1][0] = k[2];  kx[1][1] = 0.0;   kx[1][2] = -k[0];
  kx[2][0] = -k[1]; kx[2][1] = k[0];  kx[2][2] = 0.0;
  mat_mul(kx, kx, kx2);
  s = sin(theta);
  v = 1.0 - cos(theta);
  for (r = 0; r < 3; ++r) {
    for (c = 0; c < 3; ++c) out[r][c] = out[r][c] + s * kx[r][c] + v * kx2[r][c];
  }
}

static void noisy_relative_pose(const vo_bench_handle* h, const double* a, const double* b, int64_t index,
                                double out_pose[12]) {
  double ra[3][3], rb[3][3], rg[3][3], exp_w[3][3], yaw[3][3], tmp[3][3], out[3][3];
  double d[3], tg[3], n[6], w[3], cy, sy;
  const uint64_t base = 6u * (uint64_t)index;
  int r, c, j;
  for (r = 0; r < 3; ++r) {
    for (c = 0; c < 3; ++c) {
      ra[r][c] = a[4 * r + c];
      rb[r][c] = b[4 * r + c];
    }
    d[r] = b[4 * r + 3] - a[4 * r + 3];
  }
  for (r = 0; r < 3; ++r) {
    for (c = 0; c < 3; ++c) rg[r][c] = ra[0][r] * rb[0][c] + ra[1][r] * rb[1][c] + ra[2][r] * rb[2][c];
    tg[r] = ra[0][r] * d[0] + ra[1][r] * d[1] + ra[2][r] * d[2];
  }
  for (j = 0; j < 6; ++j) n[j] = normal_at(h->sequence_seed, base + (uint64_t)j);
  w[0] = h->rotation_sigma * n[0];
  w[1] = h->rotation_sigma * n[1];
  w[2] = h->rotation_sigma * n[2];
  rodrigues(w, exp_w);
  cy = cos(h->yaw_drift);
  sy = sin(h->yaw_drift);
  yaw[0][0] = cy;  yaw[0][1] = 0.0; yaw[0][2] = sy;
  yaw[1][0] = 0.0; yaw[1][1] = 1.0; yaw[1][2] = 0.0;
  yaw[2][0] = -sy; yaw[2][1] = 0.0; yaw[2][2] = cy;
  mat_mul(rg, exp_w, tmp);
  mat_mul(tmp, yaw, out);
  for (r = 0; r < 3; ++r) {
    for (c = 0; c < 3; ++c) out_pose[4 * r + c] = out[r][c];
    out_pose[4 * r + 3] = h->scale * tg[r] + h->translation_sigma * n[3 + r];
  }
}

/* ---- a flat JSON object reader: string and number values only ---- */

static const char* skip_ws(const char* p) {
  while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
  return p;
}

/* Reads a JSON string at p (which points at '"') into out; returns the end or NULL. */
static const char* read_string(const char* p, char* out, size_t size) {
  size_t n = 0;
  if (*p != '"') return NULL;
  ++p;
  while (*p != '"') {
    char ch = *p;
    if (ch == '\0') return NULL;
    if (ch == '\\') {
      ++p;
      switch (*p) {
        case '"': ch = '"'; break;
        case '\\': ch = '\\'; break;
        case '/': ch = '/'; break;
        case 'n': ch = '\n'; break;
        case 't': ch = '\t'; break;
        default: return NULL; /* \u escapes are not needed by this example */
      }
    }
    if (n + 1 >= size) return NULL;
    out[n++] = ch;
    ++p;
  }
  out[n] = '\0';
  return p + 1;
}

static int parse_config(vo_bench_handle* h, const char* json, char* gt_path, size_t gt_size) {
  const char* p = skip_ws(json);
  char key[64], text[64];
  gt_path[0] = '\0';
  if (*p++ != '{') return snprintf(h->error, sizeof h->error, "config: expected a JSON object"), -1;
  p = skip_ws(p);
  if (*p == '}') return 0;
  for (;;) {
    p = read_string(skip_ws(p), key, sizeof key);
    if (p == NULL) return snprintf(h->error, sizeof h->error, "config: expected a key string"), -1;
    p = skip_ws(p);
    if (*p++ != ':') return snprintf(h->error, sizeof h->error, "config: expected ':' after \"%s\"", key), -1;
    p = skip_ws(p);
    if (strcmp(key, "gt_path") == 0) {
      p = read_string(p, gt_path, gt_size);
      if (p == NULL) return snprintf(h->error, sizeof h->error, "config: gt_path must be a string"), -1;
    } else {
      char* end = NULL;
      size_t n = strcspn(p, ",} \t\r\n");
      if (n == 0 || n >= sizeof text) {
        return snprintf(h->error, sizeof h->error, "config: \"%s\" needs a number", key), -1;
      }
      memcpy(text, p, n);
      text[n] = '\0';
      if (strcmp(key, "seed") == 0) {
        h->seed = (uint64_t)strtoull(text, &end, 10);
      } else {
        const double value = strtod(text, &end);
        if (strcmp(key, "rotation_sigma") == 0) h->rotation_sigma = value;
        else if (strcmp(key, "translation_sigma") == 0) h->translation_sigma = value;
        else if (strcmp(key, "scale") == 0) h->scale = value;
        else if (strcmp(key, "yaw_drift") == 0) h->yaw_drift = value;
        else return snprintf(h->error, sizeof h->error, "config: unknown key \"%s\"", key), -1;
      }
      if (end == NULL || *end != '\0') {
        return snprintf(h->error, sizeof h->error, "config: \"%s\": '%s' is not a number", key, text), -1;
      }
      p += n;
    }
    p = skip_ws(p);
    if (*p == '}') return 0;
    if (*p++ != ',') return snprintf(h->error, sizeof h->error, "config: expected ',' or '}'"), -1;
  }
}

static int read_poses(vo_bench_handle* h, const char* path) {
  FILE* file = fopen(path, "r");
  char line[1024];
  size_t capacity = 0, line_number = 0;
  if (file == NULL) return snprintf(h->error, sizeof h->error, "%s: cannot open the GT pose file", path), -1;
  while (fgets(line, sizeof line, file) != NULL) {
    char* p = line;
    int k;
    ++line_number;
    if (strspn(line, " \t\r\n") == strlen(line)) continue;
    if (h->num_poses == capacity) {
      double* grown;
      capacity = capacity ? 2 * capacity : 256;
      grown = (double*)realloc(h->poses, capacity * 12 * sizeof(double));
      if (grown == NULL) {
        fclose(file);
        return snprintf(h->error, sizeof h->error, "%s: out of memory", path), -1;
      }
      h->poses = grown;
    }
    for (k = 0; k < 12; ++k) {
      char* end = NULL;
      h->poses[12 * h->num_poses + (size_t)k] = strtod(p, &end);
      if (end == p) {
        fclose(file);
        return snprintf(h->error, sizeof h->error, "%s:%zu: found %d numbers; expected 12", path, line_number, k), -1;
      }
      p = end;
    }
    ++h->num_poses;
  }
  fclose(file);
  return 0;
}

/* ---- the function table ---- */

static vo_bench_handle* example_create(const char* config_json, char* error, size_t error_size) {
  char gt_path[4096];
  vo_bench_handle* h = (vo_bench_handle*)calloc(1, sizeof *h);
  if (h == NULL) return NULL;
  h->scale = 1.0;
  h->previous = -1;
  if (parse_config(h, config_json, gt_path, sizeof gt_path) != 0 ||
      (gt_path[0] == '\0' && snprintf(h->error, sizeof h->error, "config: gt_path is required") > 0) ||
      (gt_path[0] != '\0' && read_poses(h, gt_path) != 0)) {
    snprintf(error, error_size, "%s", h->error);
    free(h->poses);
    free(h);
    return NULL;
  }
  return h;
}

static void example_destroy(vo_bench_handle* h) {
  if (h == NULL) return;
  free(h->poses);
  free(h);
}

static int32_t example_begin_sequence(vo_bench_handle* h, const vo_bench_sequence_info* info) {
  uint64_t hash = UINT64_C(0xcbf29ce484222325);
  const unsigned char* id = (const unsigned char*)info->sequence_id;
  for (; *id != 0; ++id) {
    hash ^= *id;
    hash *= UINT64_C(0x100000001b3);
  }
  h->sequence_seed = h->seed ^ hash;
  h->previous = -1;
  return VO_BENCH_OK;
}

static int32_t example_process_frame(vo_bench_handle* h, const vo_bench_frame* frame, double out_pose[12]) {
  const int64_t previous = h->previous;
  if (frame->index < 0 || (uint64_t)frame->index >= h->num_poses) {
    snprintf(h->error, sizeof h->error, "frame %lld has no GT pose (the file has %zu)", (long long)frame->index,
             h->num_poses);
    return VO_BENCH_ERROR;
  }
  h->previous = frame->index;
  if (previous < 0) return VO_BENCH_FIRST_FRAME;
  noisy_relative_pose(h, h->poses + 12 * (size_t)previous, h->poses + 12 * (size_t)frame->index, frame->index,
                      out_pose);
  return VO_BENCH_OK;
}

static int32_t example_end_sequence(vo_bench_handle* h) {
  h->previous = -1;
  return VO_BENCH_OK;
}

static const char* example_last_error(vo_bench_handle* h) { return h->error; }

static const vo_bench_plugin kPlugin = {
    EXAMPLE_PLUGIN_ABI_VERSION, (uint32_t)sizeof(vo_bench_plugin), "example_oracle", VO_BENCH_METRIC,
    example_create, example_destroy, example_begin_sequence, example_process_frame, example_end_sequence,
    example_last_error};

#ifndef EXAMPLE_PLUGIN_NO_ENTRY
__attribute__((visibility("default"))) const vo_bench_plugin* vo_bench_plugin_v1(uint32_t host_abi_version) {
  (void)host_abi_version; /* a v1 plugin serves every host that asks for the v1 entry */
  return &kPlugin;
}
#else
__attribute__((visibility("default"))) const char* example_plugin_without_entry(void) { return kPlugin.name; }
#endif
