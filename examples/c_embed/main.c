/* Embed isph in a C program: run the 2D dam break for 0.5 s of coupling steps and
 * print the corner pressure and the right-wall force after each step.
 *
 *   cargo build --release -p isph-capi
 *   gcc -std=c11 -Wall -Wextra -Werror -Iinclude examples/c_embed/main.c \
 *       target/release/libisph.a -lpthread -ldl -lm -o dam_break_c
 *   ./dam_break_c cases/dam_break_2d.toml 0.5 0.01
 */
#include <stdio.h>
#include <stdlib.h>

#include "isph.h"

static int fail(IsphComponent *h, const char *what, enum IsphStatus s) {
  char msg[1024] = "";
  size_t needed = 0;
  if (h != NULL) {
    isph_last_error(h, msg, sizeof msg, &needed);
  }
  fprintf(stderr, "%s failed with status %d: %s\n", what, (int)s, msg);
  isph_component_free(h);
  return 1;
}

int main(int argc, char **argv) {
  const char *case_path = argc > 1 ? argv[1] : "cases/dam_break_2d.toml";
  double t_end = argc > 2 ? atof(argv[2]) : 0.5;
  double h = argc > 3 ? atof(argv[3]) : 0.01;

  if (isph_abi_version() != ISPH_ABI_VERSION) {
    fprintf(stderr, "library ABI %u, header ABI %d\n", isph_abi_version(), ISPH_ABI_VERSION);
    return 1;
  }
  IsphComponent *c = NULL;
  enum IsphStatus s = isph_component_new_from_file(case_path, &c);
  if (s != ISPH_STATUS_OK) return fail(c, "create", s);
  if ((s = isph_initialize(c)) != ISPH_STATUS_OK) return fail(c, "initialize", s);

  size_t corner = 0, right = 0;
  if ((s = isph_probe_index(c, "p_corner", &corner)) != ISPH_STATUS_OK)
    return fail(c, "probe_index", s);
  if ((s = isph_body_index(c, "tank.right", &right)) != ISPH_STATUS_OK)
    return fail(c, "body_index", s);

  double t = 0.0;
  int n = (int)(t_end / h + 0.5);
  for (int k = 0; k < n; ++k) {
    IsphStepReport rep;
    if ((s = isph_do_step(c, t, h, &rep)) != ISPH_STATUS_OK) return fail(c, "do_step", s);
    if ((s = isph_time(c, &t)) != ISPH_STATUS_OK) return fail(c, "time", s);
    double p = 0.0;
    IsphBodyLoad load;
    if ((s = isph_probe_value(c, corner, &p)) != ISPH_STATUS_OK) return fail(c, "probe_value", s);
    if ((s = isph_body_load(c, right, &load)) != ISPH_STATUS_OK) return fail(c, "body_load", s);
    printf("t=%.17g p_corner=%.17g fx_right=%.17g substeps=%u\n", t, p, load.force[0],
           rep.substeps);
  }
  if ((s = isph_terminate(c)) != ISPH_STATUS_OK) return fail(c, "terminate", s);
  isph_component_free(c);
  return 0;
}
