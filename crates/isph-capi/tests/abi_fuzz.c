/* Random call sequences against the C ABI's state machine (issue 33).
 *
 *   abi_fuzz SEED CALLS
 *
 * Up to three handles live at once, on two tiny cases (A, and B with another d0 so
 * that its states are foreign to A). Each call picks a handle (or NULL) and an entry
 * point with good and bad arguments: NULL and short buffers, size queries, NaN and
 * infinite numbers, a wrong t, unknown names and indices, foreign, truncated, damaged
 * and random state buffers, calls before initialize and after terminate. Checked:
 * every status is one of the header's; the statuses the header promises (NULL for a
 * NULL argument, a size query OK, BUFFER_TOO_SHORT with the buffer untouched,
 * LIFECYCLE after terminate, INVALID_ARGUMENT for a bad t or step, STATE_ERROR for a
 * bad buffer); and a refused call changes nothing: the handle's saved state is the
 * same bytes before and after. Memory errors and leaks are left to the sanitizer or
 * valgrind the test runs this under. Exit 0 when every check held.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "isph.h"

static const char *CASE_A =
    "name = \"fuzz_a\"\ndimension = 2\n"
    "[constants]\nrho0 = 1000.0\nnu = 1.0e-6\ngravity = [0.0, -9.81]\n"
    "[particles]\nd0 = 0.025\nh_over_d0 = 1.3\nwall_layers = 4\n"
    "[time]\nend = 1.0\ndt = 1.0e-3\n"
    "[tank]\nname = \"tank\"\nsplit_walls = true\nmin = [0.0, 0.0]\nmax = [0.3, 0.3]\n"
    "[[water]]\nmin = [0.0, 0.0]\nmax = [0.1, 0.15]\n"
    "[[obstacles]]\nname = \"plate\"\nmin = [0.2, 0.0]\nmax = [0.225, 0.2]\nmovable = true\n"
    "[[probes]]\nname = \"p_corner\"\nkind = \"pressure\"\nposition = [0.0, 0.0]\n"
    "[[probes]]\nname = \"front\"\nkind = \"front\"\n"
    "[output]\nprobe_interval = 0.01\n";

static uint64_t rng_state;
static uint64_t next_u64(void) {
  rng_state ^= rng_state << 13;
  rng_state ^= rng_state >> 7;
  rng_state ^= rng_state << 17;
  return rng_state;
}
static unsigned pick(unsigned n) { return (unsigned)(next_u64() % n); }

static long n_calls, n_checks;
static int failures;

#define CHECK(cond, ...)                                                 \
  do {                                                                   \
    ++n_checks;                                                          \
    if (!(cond)) {                                                       \
      fprintf(stderr, "call %ld: check failed: %s: ", n_calls, #cond);  \
      fprintf(stderr, __VA_ARGS__);                                      \
      fputc('\n', stderr);                                               \
      if (++failures > 20) exit(1);                                      \
    }                                                                    \
  } while (0)

/* How often each status came back, and how many do_step calls stepped. */
static long seen[ISPH_STATUS_CG_NOT_CONVERGED + 1], steps_ok;

static IsphStatus known(IsphStatus s, const char *call) {
  if (s >= ISPH_STATUS_OK && s <= ISPH_STATUS_CG_NOT_CONVERGED) ++seen[s];
  CHECK(s >= ISPH_STATUS_OK && s <= ISPH_STATUS_CG_NOT_CONVERGED, "%s: status %d", call, (int)s);
  return s;
}

enum { CREATED, RUNNING, TERMINATED };
typedef struct {
  IsphComponent *h;
  int ok;   /* creation succeeded */
  int life; /* CREATED, RUNNING, TERMINATED */
  int case_b;
  int whole; /* made from a whole case text (not a truncated one) */
} Slot;

static Slot slots[3];
static char *case_b_text;
/* The last state saved from a case-A and a case-B handle. */
static uint8_t *saved[2];
static size_t saved_len[2];

/* The handle's saved state (malloc'd) or NULL when it cannot be saved now. */
static uint8_t *snapshot(IsphComponent *h, size_t *len) {
  size_t n = 0;
  if (isph_save_state(h, NULL, 0, &n) != ISPH_STATUS_OK) return NULL;
  uint8_t *b = malloc(n);
  if (isph_save_state(h, b, n, len) != ISPH_STATUS_OK) {
    free(b);
    return NULL;
  }
  return b;
}

static void keep_saved(int which, uint8_t *b, size_t n) {
  free(saved[which]);
  saved[which] = b;
  saved_len[which] = n;
}

/* A refused call must leave the saved state as it was. */
static void unchanged(IsphComponent *h, const uint8_t *before, size_t n, const char *call) {
  if (before == NULL) return;
  size_t m = 0;
  uint8_t *after = snapshot(h, &m);
  CHECK(after != NULL && m == n && memcmp(before, after, n) == 0, "%s changed the state", call);
  free(after);
}

static const double BAD[] = {NAN, INFINITY, -INFINITY, -1.0, 0.0, 1e300, -0.0, 5e-324};

static void op_create(Slot *s) {
  if (s->h != NULL) isph_component_free(s->h);
  memset(s, 0, sizeof *s);
  IsphStatus st;
  switch (pick(8)) {
    case 0:
      CHECK(known(isph_component_new_from_toml(CASE_A, NULL), "new") == ISPH_STATUS_NULL_POINTER,
            "NULL out");
      return;
    case 1:
      st = known(isph_component_new_from_toml(NULL, &s->h), "new");
      CHECK(st == ISPH_STATUS_NULL_POINTER, "NULL text: %d", (int)st);
      break;
    case 2:
      st = known(isph_component_new_from_toml("name = [\n\xff\xfe", &s->h), "new");
      CHECK(st == ISPH_STATUS_INVALID_UTF8 || st == ISPH_STATUS_CASE_ERROR, "bad text: %d", (int)st);
      break;
    case 3:
      st = known(isph_component_new_from_file("/nonexistent/case.toml", &s->h), "new");
      CHECK(st == ISPH_STATUS_CASE_ERROR, "missing file: %d", (int)st);
      break;
    case 4: {
      /* Case A cut short at a random byte: refused or (rarely) accepted, never a crash. */
      size_t n = strlen(CASE_A), k = pick((unsigned)n);
      char *t = malloc(k + 1);
      memcpy(t, CASE_A, k);
      t[k] = 0;
      st = known(isph_component_new_from_toml(t, &s->h), "new");
      free(t);
      s->ok = st == ISPH_STATUS_OK;
      break;
    }
    case 5:
    case 6:
      st = known(isph_component_new_from_toml(CASE_A, &s->h), "new");
      CHECK(st == ISPH_STATUS_OK, "case A: %d", (int)st);
      s->ok = st == ISPH_STATUS_OK;
      s->whole = 1;
      break;
    default:
      st = known(isph_component_new_from_toml(case_b_text, &s->h), "new");
      CHECK(st == ISPH_STATUS_OK, "case B: %d", (int)st);
      s->ok = st == ISPH_STATUS_OK;
      s->case_b = 1;
      s->whole = 1;
  }
  CHECK(s->h != NULL, "a handle is returned also on failure");
  if (!s->ok) {
    /* A failed handle answers last_error and refuses the rest. */
    size_t n = 0;
    CHECK(known(isph_last_error(s->h, NULL, 0, &n), "last_error") == ISPH_STATUS_OK && n > 1,
          "the creation error has a text");
    CHECK(known(isph_initialize(s->h), "initialize") == ISPH_STATUS_LIFECYCLE_ERROR, "failed handle");
  }
}

static void op_step(Slot *s) {
  IsphComponent *h = s->h;
  double t = 0.0;
  IsphStatus ts = known(isph_time(h, &t), "time");
  double step = (double[]){1e-3, 2e-3, 5e-3, 1e-2}[pick(4)];
  double tt = t;
  int bad = 0;
  switch (pick(6)) {
    case 0:
      /* A t that is not the component's (or is, within round-off). */
      tt = BAD[pick(8)];
      bad = !(fabs(tt - t) <= 1e-9 * fmax(fabs(t), 1.0));
      break;
    case 1: {
      /* A step that is no step: NaN, infinite, negative, zero, or one below the
       * time resolution (a denormal). */
      static const double STEPS[] = {NAN, INFINITY, -INFINITY, -1.0, 0.0, -0.0, 5e-324};
      step = STEPS[pick(7)];
      bad = 1;
      break;
    }
    case 2:
      tt = t + 0.5;
      bad = 1;
      break;
    default:
      break;
  }
  size_t n = 0;
  uint8_t *before = snapshot(h, &n);
  IsphStepReport rep;
  IsphStatus st = known(isph_do_step(h, tt, step, pick(4) ? &rep : NULL), "do_step");
  if (h == NULL) {
    CHECK(st == ISPH_STATUS_NULL_POINTER, "NULL handle: %d", (int)st);
  } else if (!s->ok || s->life != RUNNING) {
    CHECK(st == ISPH_STATUS_LIFECYCLE_ERROR, "do_step in life %d: %d", s->life, (int)st);
  } else if (bad || ts != ISPH_STATUS_OK) {
    CHECK(st == ISPH_STATUS_INVALID_ARGUMENT, "t = %g, step = %g: %d", tt, step, (int)st);
  } else {
    CHECK(st == ISPH_STATUS_OK || st == ISPH_STATUS_SOLVER_ERROR ||
              st == ISPH_STATUS_CG_NOT_CONVERGED,
          "do_step: %d", (int)st);
  }
  if (st == ISPH_STATUS_OK) ++steps_ok;
  if (st != ISPH_STATUS_OK && h != NULL) unchanged(h, before, n, "a refused do_step");
  free(before);
}

static void op_read(Slot *s) {
  IsphComponent *h = s->h;
  int live = h != NULL && s->ok && s->life != TERMINATED;
  size_t n = 0, idx = 0;
  double v = 0.0;
  IsphStatus st;
  switch (pick(9)) {
    case 0:
      st = known(isph_time(h, pick(2) ? &v : NULL), "time");
      CHECK(h != NULL || st == ISPH_STATUS_NULL_POINTER, "NULL handle");
      break;
    case 1: {
      const char *names[] = {"p_corner", "front", "nope", NULL, ""};
      unsigned k = pick(5);
      st = known(isph_probe_index(h, names[k], &idx), "probe_index");
      if (live && k == 3) CHECK(st == ISPH_STATUS_NULL_POINTER, "NULL name: %d", (int)st);
      if (live && (k == 2 || k == 4)) CHECK(st == ISPH_STATUS_UNKNOWN_NAME, "unknown: %d", (int)st);
      if (live && s->whole && k < 2) CHECK(st == ISPH_STATUS_OK && idx == k, "probe %u: %d", k, (int)st);
      break;
    }
    case 2:
      st = known(isph_probe_value(h, pick(4), pick(5) ? &v : NULL), "probe_value");
      break;
    case 3: {
      double buf[4] = {-7.0, -7.0, -7.0, -7.0};
      size_t count = 0;
      int counted = isph_probe_count(h, &count) == ISPH_STATUS_OK && count > 0 && count < 4;
      unsigned mode = pick(4);
      size_t len = mode == 0 ? 0 : mode == 1 ? count - 1 : 4;
      double *b = mode == 0 || mode == 3 ? NULL : buf;
      st = known(isph_probe_values(h, b, len, &n), "probe_values");
      live = live && counted;
      if (live && mode == 0) CHECK(st == ISPH_STATUS_OK && n == count, "size query: %d, %zu", (int)st, n);
      if (live && mode == 1) CHECK(st == ISPH_STATUS_BUFFER_TOO_SHORT && buf[0] == -7.0, "short: %d", (int)st);
      if (live && mode == 3) CHECK(st == ISPH_STATUS_NULL_POINTER, "NULL buffer, len 4: %d", (int)st);
      if (live && mode == 2) CHECK(st == ISPH_STATUS_OK && buf[3] == -7.0, "values: %d", (int)st);
      break;
    }
    case 4: {
      const char *names[] = {"plate", "tank.left", "tank", NULL};
      unsigned k = pick(4);
      st = known(isph_body_index(h, names[k], &idx), "body_index");
      if (live && k == 3) CHECK(st == ISPH_STATUS_NULL_POINTER, "NULL body name: %d", (int)st);
      break;
    }
    case 5: {
      IsphBodyLoad l;
      st = known((pick(2) ? isph_body_load : isph_body_mean_load)(h, pick(6), pick(5) ? &l : NULL),
                 "body_load");
      if (live) CHECK(st == ISPH_STATUS_OK || st == ISPH_STATUS_UNKNOWN_NAME ||
                          st == ISPH_STATUS_NULL_POINTER,
                      "body_load: %d", (int)st);
      break;
    }
    case 6: {
      st = known(isph_free_surface_count(h, &n), "free_surface_count");
      size_t m = n, need = 0;
      unsigned mode = pick(3);
      size_t len = mode == 0 ? 0 : mode == 1 ? 3 * m / 2 : 3 * m;
      double *p = len ? malloc(len * sizeof *p) : NULL, *u = len ? malloc(len * sizeof *u) : NULL;
      if (p) p[0] = -7.0;
      st = known(isph_free_surface(h, p, u, len, &need), "free_surface");
      if (live && s->life == RUNNING && st == ISPH_STATUS_OK) CHECK(need == 3 * m, "needed %zu for %zu", need, m);
      if (live && mode == 1 && m > 0) CHECK(st == ISPH_STATUS_BUFFER_TOO_SHORT && p[0] == -7.0, "short: %d", (int)st);
      free(p);
      free(u);
      break;
    }
    case 7: {
      char msg[8];
      memset(msg, 'x', sizeof msg);
      unsigned mode = pick(3);
      st = known(isph_last_error(h, mode ? msg : NULL, mode == 1 ? 2 : mode == 2 ? 8 : 0, &n), "last_error");
      if (h != NULL && mode == 0) CHECK(st == ISPH_STATUS_OK, "size query: %d", (int)st);
      if (h != NULL && mode == 1 && n > 2) CHECK(st == ISPH_STATUS_BUFFER_TOO_SHORT && msg[0] == 'x', "short: %d", (int)st);
      if (st == ISPH_STATUS_OK && mode == 2) CHECK(memchr(msg, 0, 8) != NULL, "NUL-terminated");
      break;
    }
    default:
      st = known(isph_probe_count(h, pick(4) ? &n : NULL), "probe_count");
      st = known(isph_body_count(h, pick(4) ? &n : NULL), "body_count");
  }
}

static void op_motion(Slot *s) {
  IsphComponent *h = s->h;
  IsphRigidMotion m;
  memset(&m, 0, sizeof m);
  m.position[0] = 0.2125;
  m.position[1] = 0.1;
  m.orientation[0] = 1.0;
  m.velocity[0] = pick(2) ? 0.05 : 0.0;
  unsigned mode = pick(5);
  if (mode == 1) m.velocity[pick(3)] = BAD[pick(3)];
  if (mode == 2) m.orientation[0] = 0.0;
  /* Valid, but fast enough to drive the plate through the tank's wall within a few
   * sub-steps: the next do_step fails part-way (SOLVER_ERROR) and must roll back. */
  if (mode == 4) m.velocity[0] = 50.0;
  size_t idx = mode == 4 ? 3 /* the plate */ : pick(5), n = 0;
  uint8_t *before = h ? snapshot(h, &n) : NULL;
  IsphStatus st = known(isph_set_body_motion(h, idx, mode == 3 ? NULL : &m), "set_body_motion");
  if (h != NULL && s->ok && s->life != TERMINATED && mode == 3)
    CHECK(st == ISPH_STATUS_NULL_POINTER, "NULL motion: %d", (int)st);
  if (h != NULL && s->ok && s->life != TERMINATED && mode == 1)
    CHECK(st != ISPH_STATUS_OK, "a NaN velocity was accepted");
  if (st != ISPH_STATUS_OK && h != NULL) unchanged(h, before, n, "a refused set_body_motion");
  free(before);
}

static void op_state(Slot *s) {
  IsphComponent *h = s->h;
  int live = h != NULL && s->ok && s->life != TERMINATED;
  size_t n = 0, need = 0;
  uint8_t *mine = h ? snapshot(h, &n) : NULL;
  CHECK(!live || mine != NULL, "a live handle saves its state");
  unsigned mode = pick(8);
  if (mode == 0) {
    /* Save: a size query, a short buffer, a full one. */
    IsphStatus st = known(isph_save_state(h, NULL, 0, &need), "save_state");
    if (live) CHECK(st == ISPH_STATUS_OK && need == n, "size query: %d", (int)st);
    if (live && n > 1) {
      uint8_t *b = malloc(n);
      memset(b, 0xab, n);
      st = known(isph_save_state(h, b, n - 1, &need), "save_state");
      CHECK(st == ISPH_STATUS_BUFFER_TOO_SHORT && b[0] == 0xab, "short: %d", (int)st);
      free(b);
    }
    if (mine != NULL) {
      keep_saved(s->case_b, mine, n);
      mine = NULL;
    }
    free(mine);
    return;
  }
  /* Restore: a good buffer of this case, the other case's, a truncated, damaged or
   * random one, NULL. */
  const uint8_t *buf = NULL;
  size_t len = 0;
  uint8_t *tmp = NULL;
  int expect_state_error = 0;
  switch (mode) {
    case 1:
    case 2:
      buf = saved[s->case_b];
      len = saved_len[s->case_b];
      break;
    case 3:
      buf = saved[!s->case_b];
      len = saved_len[!s->case_b];
      expect_state_error = buf != NULL;
      break;
    case 4:
    case 5:
      if (saved[s->case_b] != NULL) {
        len = saved_len[s->case_b];
        tmp = malloc(len);
        memcpy(tmp, saved[s->case_b], len);
        if (mode == 4) len = pick((unsigned)len);
        else tmp[pick((unsigned)len)] ^= (uint8_t)(1u << pick(8));
        buf = tmp;
        expect_state_error = 1;
      }
      break;
    case 6:
      len = 1 + pick(200);
      tmp = malloc(len);
      for (size_t i = 0; i < len; ++i) tmp[i] = (uint8_t)next_u64();
      buf = tmp;
      expect_state_error = 1;
      break;
    default:
      break; /* NULL */
  }
  IsphStatus st = known(isph_restore_state(h, buf, len), "restore_state");
  if (live && buf == NULL) CHECK(st == ISPH_STATUS_NULL_POINTER, "NULL state: %d", (int)st);
  if (live && expect_state_error) CHECK(st == ISPH_STATUS_STATE_ERROR, "bad state (mode %u): %d", mode, (int)st);
  if (!live && h != NULL && s->ok && buf != NULL)
    CHECK(st == ISPH_STATUS_LIFECYCLE_ERROR, "after terminate: %d", (int)st);
  if (st != ISPH_STATUS_OK && h != NULL) unchanged(h, mine, n, "a refused restore_state");
  if (st == ISPH_STATUS_OK && h != NULL) {
    size_t m = 0;
    uint8_t *now = snapshot(h, &m);
    /* The restored state has the buffer's size (restoring sorts the particles by cell
     * again, so its bytes may come in another order). */
    CHECK(now != NULL && m == len, "restored state size %zu of %zu", m, len);
    free(now);
  }
  free(tmp);
  free(mine);
}

static void op_initialize(Slot *s) {
  IsphComponent *h = s->h;
  IsphStatus st = known(isph_initialize(h), "initialize");
  if (h == NULL) CHECK(st == ISPH_STATUS_NULL_POINTER, "NULL: %d", (int)st);
  else if (s->ok && s->life == CREATED) {
    CHECK(st == ISPH_STATUS_OK, "initialize: %d", (int)st);
    if (st == ISPH_STATUS_OK) s->life = RUNNING;
  } else
    CHECK(st == ISPH_STATUS_LIFECYCLE_ERROR, "initialize in life %d: %d", s->life, (int)st);
}

static void op_life(Slot *s) {
  IsphComponent *h = s->h;
  if (pick(2)) {
    op_initialize(s);
  } else if (pick(4) == 0) {
    IsphStatus st = known(isph_terminate(h), "terminate");
    if (h != NULL && s->ok && s->life != TERMINATED && st == ISPH_STATUS_OK) s->life = TERMINATED;
  } else if (pick(3) == 0) {
    isph_component_free(h);
    s->h = NULL;
    s->ok = 0;
  }
}

int main(int argc, char **argv) {
  rng_state = argc > 1 ? strtoull(argv[1], NULL, 10) * 2654435761u + 1 : 1;
  long calls = argc > 2 ? atol(argv[2]) : 2000;
  /* Case B: case A at another d0, so their states are foreign to each other. */
  case_b_text = malloc(strlen(CASE_A) + 1);
  strcpy(case_b_text, CASE_A);
  char *d = strstr(case_b_text, "d0 = 0.025");
  memcpy(d, "d0 = 0.030", 10);
  isph_component_free(NULL);
  for (n_calls = 0; n_calls < calls; ++n_calls) {
    Slot *s = &slots[pick(3)];
    if (s->h == NULL || pick(40) == 0 || ((s->life == TERMINATED || !s->ok) && pick(4) == 0)) {
      op_create(s);
      continue;
    }
    /* Most handles are soon initialized, so that most calls meet a running one. */
    if (s->ok && s->life == CREATED && pick(3)) {
      op_initialize(s);
      continue;
    }
    Slot null_slot = {NULL, 0, CREATED, 0, 0};
    Slot *t = pick(25) == 0 ? &null_slot : s;
    switch (pick(10)) {
      case 0:
      case 1:
      case 2:
        op_step(t);
        break;
      case 3:
      case 4:
        op_read(t);
        break;
      case 5:
        op_motion(t);
        break;
      case 6:
      case 7:
        op_state(t);
        break;
      default:
        op_life(t);
    }
  }
  for (int i = 0; i < 3; ++i) isph_component_free(slots[i].h);
  keep_saved(0, NULL, 0);
  keep_saved(1, NULL, 0);
  free(case_b_text);
  /* The run must have met the paths it checks: steps taken, and steps that failed
   * part-way and were rolled back. */
  if (calls >= 1000) {
    CHECK(steps_ok > 0, "no step was taken");
    CHECK(seen[ISPH_STATUS_SOLVER_ERROR] > 0, "no step failed part-way: the rollback went untested");
  }
  printf("abi_fuzz: %ld calls, %ld checks, %d failed; %ld steps taken; statuses", n_calls,
         n_checks, failures, steps_ok);
  for (int i = 0; i <= ISPH_STATUS_CG_NOT_CONVERGED; ++i) printf(" %d:%ld", i, seen[i]);
  printf("\n");
  return failures != 0;
}
