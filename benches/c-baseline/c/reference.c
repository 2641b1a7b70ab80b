/*
 * The reference case (../shared/reference-case.md) as a C programmer would write it
 * for speed: the bicycle model (bounce z, pitch a, front and rear wheel hop) with each
 * axle lumped (two corners), linear springs at the design position, quadratic dampers,
 * bump stops 60 mm in jounce and 80 mm in rebound from static, tires that push but
 * never pull, the 3 cm 3 Hz sine from the front wheel's station at t = 0 (the rear a
 * wheelbase behind), classical RK4 at a fixed step with the step that holds the rear
 * wheel's kink split at it (as jounce and benches/common/handwritten.rs do).
 *
 * Straight-line, every constant folded, built by build.rs with -O3 -march=native: the
 * peer the issue "throughput" measures jounce against. It is written from the case's
 * equations, not generated from jounce, and tests/handwritten.rs checks it follows the
 * generic model to round-off (it may use fused multiply-adds: C's default contraction).
 *
 * State x = [z, a, zf, zr, z', a', zf', zr'] in m, rad, m/s, rad/s.
 */
#include <math.h>
#include <stddef.h>

#define PI 3.14159265358979323846

/* Case values, per axle (two corners) where the bicycle lumps them. */
#define M_BODY 1276.0      /* [kg] */
#define I_PITCH 1523.0     /* [kg m^2] */
#define A_FRONT 1.016      /* CG to front axle [m] */
#define WHEELBASE 2.578    /* [m] */
#define B_REAR (WHEELBASE - A_FRONT)
#define GRAV 9.81          /* [m/s^2] */
#define SPEED (60.0 / 3.6) /* [m/s] */
#define K_SPRING (2.0 * 30570.0)  /* [N/m] */
#define C_DAMPER (2.0 * 3000.0)   /* [N s^2/m^2] */
#define K_TIRE (2.0 * 228000.0)   /* [N/m] */
#define C_TIRE (2.0 * 100.0)      /* [N s/m] */
#define K_STOP (2.0 * 300000.0)   /* [N/m] */
#define GAP_JOUNCE 0.06           /* [m] */
#define GAP_REBOUND 0.08          /* [m] */
#define AMPLITUDE 0.03            /* [m] */
#define ROAD_HZ 3.0               /* at SPEED [Hz] */

static const double MW[2] = {2.0 * 31.5, 2.0 * 30.0}; /* [kg] */

/* Static loads: each spring carries its lever-rule share, each tire that plus its
 * wheel's weight; the strut's static extension e0 is the wheel's sag, the spring is
 * free a load/k beyond it. */
struct statics {
    double e0[2], e_free[2];
};

static struct statics statics(void) {
    struct statics s;
    double load[2] = {M_BODY * GRAV * B_REAR / WHEELBASE, M_BODY * GRAV * A_FRONT / WHEELBASE};
    for (int k = 0; k < 2; k++) {
        s.e0[k] = (load[k] + MW[k] * GRAV) / K_TIRE;
        s.e_free[k] = s.e0[k] + load[k] / K_SPRING;
    }
    return s;
}

static inline double pos(double x) { return x > 0.0 ? x : 0.0; }

/* dx/dt at time t; tb (the step's midpoint) says which side of a road's start the
 * step lies, so the start is never inside an RK4 stage. */
static inline void rhs(const struct statics *s, double t, double tb, const double *x, double *dx) {
    const double w = 2.0 * PI * ROAD_HZ / SPEED; /* [rad/m] */
    double sa = sin(x[1]), ca = cos(x[1]);
    double zp[2] = {x[0] + A_FRONT * sa, x[0] - B_REAR * sa};
    double vp[2] = {x[4] + A_FRONT * ca * x[5], x[4] - B_REAR * ca * x[5]};
    double station[2] = {0.0, -WHEELBASE};
    double f[2], tire[2];
    for (int k = 0; k < 2; k++) {
        double e = zp[k] - x[2 + k], v = vp[k] - x[6 + k];
        double d = e - s->e0[k];
        f[k] = -K_SPRING * (e - s->e_free[k]) - C_DAMPER * v * fabs(v) + K_STOP * pos(-d - GAP_JOUNCE) -
               K_STOP * pos(d - GAP_REBOUND);
        double zr = 0.0, vr = 0.0;
        if (station[k] + SPEED * tb >= 0.0) {
            double arg = w * (station[k] + SPEED * t);
            zr = AMPLITUDE * sin(arg);
            vr = AMPLITUDE * w * SPEED * cos(arg);
        }
        double et = x[2 + k] - zr;
        double ft = -K_TIRE * et - C_TIRE * (x[6 + k] - vr);
        tire[k] = (et < 0.0 && ft > 0.0) ? ft : 0.0;
    }
    dx[0] = x[4];
    dx[1] = x[5];
    dx[2] = x[6];
    dx[3] = x[7];
    dx[4] = (f[0] + f[1]) / M_BODY - GRAV;
    dx[5] = (A_FRONT * f[0] - B_REAR * f[1]) * ca / I_PITCH;
    dx[6] = (tire[0] - f[0]) / MW[0] - GRAV;
    dx[7] = (tire[1] - f[1]) / MW[1] - GRAV;
}

static inline void step(const struct statics *s, double t, double h, double *x) {
    double tb = t + 0.5 * h;
    double k1[8], k2[8], k3[8], k4[8], y[8];
    rhs(s, t, tb, x, k1);
    for (int i = 0; i < 8; i++) y[i] = x[i] + 0.5 * h * k1[i];
    rhs(s, t + 0.5 * h, tb, y, k2);
    for (int i = 0; i < 8; i++) y[i] = x[i] + 0.5 * h * k2[i];
    rhs(s, t + 0.5 * h, tb, y, k3);
    for (int i = 0; i < 8; i++) y[i] = x[i] + h * k3[i];
    rhs(s, t + h, tb, y, k4);
    for (int i = 0; i < 8; i++) x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
}

/* Runs from x (8 doubles, overwritten with the final state) over [0, t_end] at dt;
 * if states is not NULL, writes the state after every step there (8 doubles a step,
 * room for ceil(t_end/dt) steps). Returns the number of steps. */
size_t jounce_c_reference_run(double *x, double dt, double t_end, double *states) {
    struct statics s = statics();
    size_t n = (size_t)ceil(t_end / dt - 1e-9);
    double kink = WHEELBASE / SPEED;
    for (size_t k = 0; k < n; k++) {
        double a = (double)k * dt;
        double b = (k + 1 == n) ? t_end : (double)(k + 1) * dt;
        if (kink > a + 1e-9 * dt && kink < b - 1e-9 * dt) {
            step(&s, a, kink - a, x);
            step(&s, kink, b - kink, x);
        } else {
            step(&s, a, b - a, x);
        }
        if (states != NULL)
            for (int i = 0; i < 8; i++) states[8 * k + i] = x[i];
    }
    return n;
}
