/* A plain C statement of the BoB model (MODEL.md sections 1-6), the baseline of scripts/bench.py.
 *
 * Default options only: evasive targets with the leaky counter and straight free motion, the speed
 * cap, synchronous updates. Written as straightforwardly as the model reads: plain arrays, a full
 * sort of all the other agents every step (insertion sort: qsort() was several times slower here),
 * pow() for the exponent. One replica; the same counter-based random streams as the Python model,
 * so it starts from the same state.
 *
 *     cc -O2 -o bob_step bob_step.c -lm
 *     ./bob_step agents=50 targets=1 k=14 steps=400000 seed=0 ...   (scripts/bench.py passes every parameter)
 *
 * Prints one JSON line: covered target-steps, tracking agent-steps, steps, CPU seconds of the stepping.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define GOLDEN 0x9E3779B97F4A7C15ULL
enum { TARGET_PLACEMENT = 2, TARGET = 3, AGENT = 4, AGENT_PLACEMENT = 1 };

static uint64_t mix64(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static double uniform(uint64_t key, int kind, int index, long step, int draw) {
    uint64_t stream = ((uint64_t)kind << 32) | (uint64_t)index;
    uint64_t h = mix64(key ^ mix64(stream + GOLDEN));
    h = mix64(h ^ mix64((uint64_t)step + 2 * GOLDEN));
    h = mix64(h ^ mix64((uint64_t)draw + 3 * GOLDEN));
    return (double)(h >> 11) * (1.0 / 9007199254740992.0);
}

/* Parameters, by name on the command line. */
static double agents, targets, k, steps, seed, v_max, arena, bound, rho, t_mem, omega, c, r_min, r_max,
    dr_search, dr_track, exponent, eps, t_speed, t_limit, t_evade, d_tt, t_radius, t_exponent, t_eps,
    reach, timeout;
static struct { const char *name; double *value; } PARAMS[] = {
    {"agents", &agents}, {"targets", &targets}, {"k", &k}, {"steps", &steps}, {"seed", &seed},
    {"v_max", &v_max}, {"arena", &arena}, {"bound", &bound}, {"rho", &rho}, {"t_mem", &t_mem},
    {"omega", &omega}, {"c", &c}, {"r_min", &r_min}, {"r_max", &r_max}, {"dr_search", &dr_search},
    {"dr_track", &dr_track}, {"exponent", &exponent}, {"eps", &eps}, {"t_speed", &t_speed},
    {"t_limit", &t_limit}, {"t_evade", &t_evade}, {"d_tt", &d_tt}, {"t_radius", &t_radius},
    {"t_exponent", &t_exponent}, {"t_eps", &t_eps}, {"reach", &reach}, {"timeout", &timeout},
};
#define N_PARAMS (sizeof PARAMS / sizeof PARAMS[0])

typedef struct { double x, y, vx, vy, radius, sx, sy, px, py; long st, pt; int tracking, has_s, has_p; } Agent;
typedef struct { double x, y, heading, vx, vy, wx, wy; long timer, encounters, escape_left; } Target;
typedef struct { double d2; int j; } Near;

/* Sum over sources of (strength / r)^d (p - p_j) / r, r = max(|p - p_j|, eps). */
static void repulse(double x, double y, const double *sx, const double *sy, int n, double strength,
                    double d, double e, double *vx, double *vy) {
    *vx = *vy = 0.0;
    for (int q = 0; q < n; q++) {
        double dx = x - sx[q], dy = y - sy[q];
        double r = fmax(sqrt(dx * dx + dy * dy), e);
        double scale = pow(strength / r, d) / r;
        *vx += scale * dx;
        *vy += scale * dy;
    }
}

static void cap(double *vx, double *vy, double limit) {
    double speed = sqrt(*vx * *vx + *vy * *vy);
    if (speed > limit) { *vx = limit * *vx / speed; *vy = limit * *vy / speed; }
}

static void head(Target *o, double heading) {
    o->heading = heading;
    o->vx = t_speed * cos(heading * M_PI / 180.0);
    o->vy = t_speed * sin(heading * M_PI / 180.0);
}

static void steer_to_waypoint(Target *o, uint64_t key, int m, long t) {
    if (hypot(o->wx - o->x, o->wy - o->y) <= reach || o->timer >= (long)timeout) {
        o->wx = arena * (uniform(key, TARGET, m, t, 0) - 0.5);
        o->wy = arena * (uniform(key, TARGET, m, t, 1) - 0.5);
        o->timer = 0;
    } else {
        o->timer++;
    }
    head(o, atan2(o->wy - o->y, o->wx - o->x) * 180.0 / M_PI);
}

static void flee(Target *o, const double *sx, const double *sy, int n) {
    double vx, vy;
    repulse(o->x, o->y, sx, sy, n, sqrt(M_PI * t_radius * t_radius / n), t_exponent, t_eps, &vx, &vy);
    o->heading = atan2(vy, vx) * 180.0 / M_PI;
    cap(&vx, &vy, t_speed);
    o->vx = vx;
    o->vy = vy;
    o->encounters++;
}

int main(int argc, char **argv) {
    for (int a = 1; a < argc; a++) {
        size_t p = 0;
        while (p < N_PARAMS && strncmp(argv[a], PARAMS[p].name, strlen(PARAMS[p].name)) != 0) p++;
        if (p == N_PARAMS || argv[a][strlen(PARAMS[p].name)] != '=') {
            fprintf(stderr, "bob_step: unknown argument %s\n", argv[a]);
            return 2;
        }
        *PARAMS[p].value = atof(argv[a] + strlen(PARAMS[p].name) + 1);
    }
    int n = (int)agents, J = (int)targets, kk = (int)k;
    uint64_t key = mix64(mix64((uint64_t)seed + GOLDEN) + 0 * GOLDEN);
    Agent *ag = calloc(n, sizeof *ag);
    Target *tg = calloc(J, sizeof *tg);
    double *x0 = malloc(n * sizeof *x0), *y0 = malloc(n * sizeof *y0), *cx = malloc(n * sizeof *cx),
           *cy = malloc(n * sizeof *cy), *tx0 = malloc(J * sizeof *tx0), *ty0 = malloc(J * sizeof *ty0),
           *ssx = malloc(n * sizeof *ssx), *ssy = malloc(n * sizeof *ssy), *nx = malloc(n * sizeof *nx),
           *ny = malloc(n * sizeof *ny);
    long *sst = malloc(n * sizeof *sst);
    int *shs = malloc(n * sizeof *shs);
    Near *near = malloc(n * sizeof *near);
    for (int i = 0; i < n; i++) {
        ag[i].x = arena * (uniform(key, AGENT_PLACEMENT, i, 0, 0) - 0.5);
        ag[i].y = arena * (uniform(key, AGENT_PLACEMENT, i, 0, 1) - 0.5);
        ag[i].radius = r_min;
    }
    for (int m = 0; m < J; m++) {
        tg[m].x = arena * (uniform(key, TARGET_PLACEMENT, m, 0, 0) - 0.5);
        tg[m].y = arena * (uniform(key, TARGET_PLACEMENT, m, 0, 1) - 0.5);
        tg[m].wx = arena * (uniform(key, TARGET, m, 0, 0) - 0.5);
        tg[m].wy = arena * (uniform(key, TARGET, m, 0, 1) - 0.5);
        tg[m].heading = 180.0 - 360.0 * uniform(key, TARGET, m, 0, 2);
    }
    long covered = 0, tracking = 0, total = (long)steps;
    struct timespec start, end;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &start);
    for (long t = 1; t <= total; t++) {
        /* Phase A: coverage from the agents' start positions, then each target's policy and move. */
        for (int i = 0; i < n; i++) { x0[i] = ag[i].x; y0[i] = ag[i].y; }
        for (int m = 0; m < J; m++) { tx0[m] = tg[m].x; ty0[m] = tg[m].y; }
        for (int m = 0; m < J; m++) {
            Target *o = &tg[m];
            int contacts = 0, others = 0;
            for (int i = 0; i < n; i++)
                if ((tx0[m] - x0[i]) * (tx0[m] - x0[i]) + (ty0[m] - y0[i]) * (ty0[m] - y0[i]) <= rho * rho) {
                    cx[contacts] = x0[i];
                    cy[contacts++] = y0[i];
                }
            covered += contacts > 0;
            double ox[J], oy[J];
            for (int q = 0; q < J; q++)
                if (q != m && (tx0[q] - o->x) * (tx0[q] - o->x) + (ty0[q] - o->y) * (ty0[q] - o->y) <= d_tt * d_tt) {
                    ox[others] = tx0[q];
                    oy[others++] = ty0[q];
                }
            if (o->encounters >= (long)t_limit) { /* escape towards the waypoint for t_evade steps */
                long left = (o->escape_left ? o->escape_left : (long)t_evade) - 1;
                steer_to_waypoint(o, key, m, t);
                o->escape_left = left;
                if (left == 0) o->encounters = 0;
            } else if (others > 0) {
                flee(o, ox, oy, others);
            } else if (contacts > 0) {
                flee(o, cx, cy, contacts);
            } else {
                o->encounters = o->encounters > 0 ? o->encounters - 1 : 0;
                head(o, o->heading);
            }
            double half = arena / 2.0;
            o->x += o->vx;
            o->y += o->vy;
            if (o->x > half || o->x < -half) {
                o->x = o->x > half ? half : -half;
                o->heading = o->heading > 0.0 ? 180.0 - o->heading : -180.0 - o->heading;
            }
            if (o->y > half || o->y < -half) {
                o->y = o->y > half ? half : -half;
                o->heading = -o->heading;
            }
        }
        /* Phase B: record modes, perceive the nearest target within rho, expire memory. */
        for (int i = 0; i < n; i++) {
            Agent *a = &ag[i];
            tracking += a->tracking;
            int best = -1;
            double best_d2 = 0.0;
            for (int m = 0; m < J; m++) {
                double d2 = (tg[m].x - a->x) * (tg[m].x - a->x) + (tg[m].y - a->y) * (tg[m].y - a->y);
                if (d2 <= rho * rho && (best < 0 || d2 < best_d2)) { best = m; best_d2 = d2; }
            }
            if (best >= 0) {
                a->has_s = a->has_p = a->tracking = 1;
                a->sx = a->px = tg[best].x;
                a->sy = a->py = tg[best].y;
                a->st = a->pt = t;
            }
            if (a->has_s && t - a->st > (long)t_mem) a->has_s = 0;
            if (a->has_p && t - a->pt > (long)t_mem) a->has_p = a->tracking = 0;
        }
        /* Phases C and D, synchronous: everyone reads the snapshot taken here. */
        for (int i = 0; i < n; i++) { shs[i] = ag[i].has_s; ssx[i] = ag[i].sx; ssy[i] = ag[i].sy; sst[i] = ag[i].st; }
        for (int i = 0; i < n; i++) {
            Agent *a = &ag[i];
            int others = 0; /* all the others, sorted by (squared distance, index): insertion sort */
            for (int j = 0; j < n; j++) {
                if (j == i) continue;
                Near new = {(x0[j] - x0[i]) * (x0[j] - x0[i]) + (y0[j] - y0[i]) * (y0[j] - y0[i]), j};
                int slot = others++;
                while (slot > 0 && near[slot - 1].d2 > new.d2) {
                    near[slot] = near[slot - 1];
                    slot--;
                }
                near[slot] = new;
            }
            int found = 0;
            long newest = 0;
            double newest_x = 0.0, newest_y = 0.0;
            for (int q = 0; q < kk; q++) {
                int j = near[q].j;
                nx[q] = x0[j];
                ny[q] = y0[j];
                if (shs[j] && (!found || sst[j] > newest)) { found = 1; newest = sst[j]; newest_x = ssx[j]; newest_y = ssy[j]; }
            }
            if (found && (!a->has_s || newest > a->st)) {
                a->has_p = a->tracking = 1;
                a->px = newest_x; a->py = newest_y; a->pt = newest;
                a->has_s = 0;
            } else if (a->has_s) {
                a->has_p = a->tracking = 1;
                a->px = a->sx; a->py = a->sy; a->pt = a->st;
            } else {
                a->has_p = a->tracking = 0;
            }
            double vx = omega * a->vx, vy = omega * a->vy;
            if (a->has_p) {
                double r = uniform(key, AGENT, i, t, 0);
                vx = omega * a->vx + c * r * (a->px - a->x);
                vy = omega * a->vy + c * r * (a->py - a->y);
            }
            if (!a->tracking && a->radius < r_max) a->radius += dr_search;
            else if (a->tracking && a->radius > r_min) a->radius -= dr_track;
            double rx, ry;
            repulse(a->x, a->y, nx, ny, kk, sqrt(M_PI * a->radius * a->radius / kk), exponent, eps, &rx, &ry);
            vx += rx;
            vy += ry;
            cap(&vx, &vy, v_max);
            a->vx = vx;
            a->vy = vy;
            a->x = fmin(fmax(a->x + vx, -bound), bound);
            a->y = fmin(fmax(a->y + vy, -bound), bound);
        }
    }
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &end);
    double seconds = (double)(end.tv_sec - start.tv_sec) + 1e-9 * (double)(end.tv_nsec - start.tv_nsec);
    printf("{\"covered\": %ld, \"tracking\": %ld, \"steps\": %ld, \"seconds\": %.6f}\n", covered, tracking, total, seconds);
    return 0;
}
