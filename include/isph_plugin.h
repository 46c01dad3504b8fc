/* isph C plugin ABI, version 1.
 *
 * A plugin is a shared library that exports
 *
 *     const IsphPluginV1 *isph_plugin_v1(void);
 *
 * returning a table of callbacks that lives as long as the library. `isph run` (or any
 * component) loads it from a case entry
 *
 *     [[plugins]]
 *     kind = "c"
 *     name = "my_plugin"
 *     path = "libmy_plugin.so"   # relative to the case file's folder
 *     config = "free text handed to create()"
 *
 * and calls, on the thread that steps the component:
 *   create       once, at initialize; returns the plugin's user data (NULL = failure);
 *   before_step  at the start of every coupling step do_step(t, h): it may prescribe the
 *                rigid motion of movable bodies by filling motions[b] and setting set[b] = 1
 *                (motions[] is pre-filled with the current poses, set[] with 0);
 *   after_step   after every coupling step, with the new outputs;
 *   terminate    once, at terminate;
 *   destroy      once, when the component is dropped (also without terminate);
 *   last_error   after a callback returned non-zero: a NUL-terminated message owned by
 *                the plugin (may be NULL).
 * Callbacks return 0 on success; any other value stops the run with an error naming
 * the plugin. Pointers in IsphPluginOutputs are valid only during the call.
 * Any callback pointer except create may be NULL (then it is not called).
 *
 * Hand-written to match crates/isph-component/src/cplugin.rs; the test
 * `c_plugin_matches_rust_coupling` (crates/isph-capi/tests/c_plugin.rs) runs a plugin
 * compiled against this header. */
#ifndef ISPH_PLUGIN_H
#define ISPH_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#define ISPH_PLUGIN_ABI_VERSION 1

#ifdef __cplusplus
extern "C" {
#endif

/* Outputs after the last step. loads: 6 values per body (fx, fy, fz, mx, my, mz), in N
 * and N m (per metre of span in 2D), moments about each body's reference point. */
typedef struct IsphPluginOutputs {
  double time;
  uint64_t steps;
  const double *probes;
  size_t n_probes;
  const double *loads;
  size_t n_bodies;
} IsphPluginOutputs;

/* Rigid motion of a body: pose of its reference point at the start of the step,
 * orientation as a unit quaternion (w, x, y, z), velocities held over the step. */
typedef struct IsphPluginMotion {
  double position[3];
  double orientation[4];
  double velocity[3];
  double angular_velocity[3];
} IsphPluginMotion;

typedef struct IsphPluginV1 {
  uint32_t abi_version; /* ISPH_PLUGIN_ABI_VERSION */
  void *(*create)(const char *config, const char *case_name, uint32_t dimension,
                  size_t n_probes, const char *const *probe_names, size_t n_bodies,
                  const char *const *body_names);
  int32_t (*before_step)(void *user, const IsphPluginOutputs *out, double t, double h,
                         IsphPluginMotion *motions, uint8_t *set);
  int32_t (*after_step)(void *user, const IsphPluginOutputs *out);
  int32_t (*terminate)(void *user, const IsphPluginOutputs *out);
  void (*destroy)(void *user);
  const char *(*last_error)(void *user);
} IsphPluginV1;

const IsphPluginV1 *isph_plugin_v1(void);

#ifdef __cplusplus
}
#endif

#endif /* ISPH_PLUGIN_H */
