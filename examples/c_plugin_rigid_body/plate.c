/* A spring-mounted plate integrated in C, as an isph plugin.
 *
 * The plate (a movable body of the case) slides horizontally on a linear spring and
 * damper, driven by the hydrodynamic force the solver reports on it:
 *
 *     m dv/dt = F_x - k (x - x0) - c v,    dx/dt = v,
 *
 * advanced once per coupling step h with symplectic Euler (v first, then the solver
 * moves the body by v h). x0 is the plate's initial position.
 *
 * Config string: "body=<name> mass=<kg/m> stiffness=<N/m/m> damping=<N s/m/m>".
 *
 *   gcc -std=c11 -Wall -Wextra -Werror -shared -fPIC -Iinclude \
 *       examples/c_plugin_rigid_body/plate.c -o examples/c_plugin_rigid_body/libplate.so
 *   isph run examples/c_plugin_rigid_body/case.toml
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "isph_plugin.h"

typedef struct Plate {
  size_t body;
  double mass, stiffness, damping;
  double x0, v;
  int started;
  char error[256];
} Plate;

static int read_key(const char *config, const char *key, char *out, size_t len) {
  const char *p = strstr(config, key);
  if (p == NULL || p[strlen(key)] != '=') return 0;
  p += strlen(key) + 1;
  size_t n = strcspn(p, " ");
  if (n + 1 > len) return 0;
  memcpy(out, p, n);
  out[n] = '\0';
  return 1;
}

static void *create(const char *config, const char *case_name, uint32_t dimension,
                    size_t n_probes, const char *const *probe_names, size_t n_bodies,
                    const char *const *body_names) {
  (void)case_name;
  (void)n_probes;
  (void)probe_names;
  char name[128], num[64];
  if (dimension != 2 || !read_key(config, "body", name, sizeof name)) return NULL;
  Plate *s = calloc(1, sizeof *s);
  if (s == NULL) return NULL;
  s->body = n_bodies;
  for (size_t b = 0; b < n_bodies; ++b)
    if (strcmp(body_names[b], name) == 0) s->body = b;
  int ok = s->body < n_bodies;
  ok = ok && read_key(config, "mass", num, sizeof num) && (s->mass = atof(num)) > 0.0;
  ok = ok && read_key(config, "stiffness", num, sizeof num);
  s->stiffness = atof(num);
  ok = ok && read_key(config, "damping", num, sizeof num);
  s->damping = atof(num);
  if (!ok) {
    free(s);
    return NULL;
  }
  return s;
}

static int32_t before_step(void *user, const IsphPluginOutputs *out, double t, double h,
                           IsphPluginMotion *motions, uint8_t *set) {
  (void)t;
  Plate *s = user;
  if (s->body >= out->n_bodies) {
    snprintf(s->error, sizeof s->error, "body %zu out of range", s->body);
    return 1;
  }
  IsphPluginMotion *m = &motions[s->body];
  if (!s->started) {
    s->x0 = m->position[0];
    s->started = 1;
  }
  double fx = out->loads[6 * s->body + 0];
  double x = m->position[0];
  double a = (fx - s->stiffness * (x - s->x0) - s->damping * s->v) / s->mass;
  s->v = s->v + h * a;
  m->velocity[0] = s->v;
  set[s->body] = 1;
  return 0;
}

static void destroy(void *user) { free(user); }

static const char *last_error(void *user) { return ((Plate *)user)->error; }

static const IsphPluginV1 TABLE = {
    ISPH_PLUGIN_ABI_VERSION, create, before_step, NULL, NULL, destroy, last_error,
};

const IsphPluginV1 *isph_plugin_v1(void) { return &TABLE; }
