/*
 * Nonlinear lumped fluid model of a hydraulic mount (activemount.mounts.nonlinear,
 * NonlinearHydraulicMount), ported to C with the same equations and laws:
 *
 *   C_1(p_1) dp_1/dt = A_r dx/dt - q_i - A_d v_d            top chamber, staged compliance
 *   dV_2/dt          = q_i + A_d v_d,  p_2 = V_2 / C_2(x_m)   bottom chamber, mean-load dependent
 *   I_i dq_i/dt      = p_1 - p_2 - (R_lam + R_turb |q_i|) q_i  inertia track
 *   m_d dv_d/dt      = A_d (p_1 - p_2) - b_d v_d + F_c(x_d, v_d)   decoupler plate in its cage
 *   dx_m/dt          = (x - x_m) / tau_m                      mean displacement
 *   F_T              = k_r x + b_r dx/dt + A_r p_1
 *
 * States are scaled by the reference units fixed at export (AM_UNIT_*), as in the
 * package.  The physical constants are tunable parameters (AM_IP_*), checked by
 * the rules of the Python classes before every use.
 *
 * Initialization: the static equilibrium at the input x of that instant (track and
 * plate at rest, V_1(p) + C_2(x) p = A_r x solved by bisection), as
 * activemount.mounts.simulate starts.
 *
 * Co-simulation: an adaptive explicit Dormand-Prince 5(4) integrator (Dormand &
 * Prince 1980; step control of Hairer, Norsett & Wanner 1993, II.4) with the error
 * measured on the scaled states, rtol = integrator_rtol (or the master's
 * tolerance), atol = integrator_atol (or 1e-3 times the master's tolerance).  The
 * decoupler contact makes the system stiff (eigenvalues near 6e4 rad/s); the step
 * controller keeps the steps inside the stability region.
 */
#include <math.h>
#include <string.h>

#include "am_model.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define P(name) (m->r[AM_VR_P + AM_IP_##name])
#define NX AM_NX
#define MAX_STEPS 2000000L

static const char *const par_names[AM_NP] = AM_P_NAMES;
static const unsigned char par_rules[AM_NP] = AM_P_RULES;   /* 0 any, 1 > 0, 2 >= 0, 3 >= 1 */

typedef struct {
    double h_next;                 /* step proposed by the last accepted step, 0 = none */
    double z[NX], k[7][NX], y[NX], e[NX];
    long steps, rejected;
    double rtol, atol;
} NonlinearWs;

/* ------------------------------------------------------------------ laws */
static double c1_law(const AmInstance *m, double p) {
    double C = P(C_10);
    if (p < 0.0) {
        C -= P(vacuum_coefficient) * pow(p / P(polynomial_unit_pa), (double)m->i[AM_II_vacuum_exponent]);
        if (P(gas_content) != 0.0) {
            double Pa = P(p_atm) + p, pa = P(p_atm);
            if (Pa <= 0.0) return INFINITY;
            C += P(gas_content) * (1.0 / (Pa * Pa) - 1.0 / (pa * pa));
        }
    } else if (p > P(p_lo)) {
        double u = (p - P(p_lo)) / (P(p_hi) - P(p_lo));
        if (u > 1.0) u = 1.0;
        C += (P(C_1s) - P(C_10)) * u * u * (3.0 - 2.0 * u);
    }
    return C;
}

static double v1_law(const AmInstance *m, double p) {
    double V = P(C_10) * p;
    if (p < 0.0) {
        int n = m->i[AM_II_vacuum_exponent];
        double U = P(polynomial_unit_pa);
        V -= P(vacuum_coefficient) * U * pow(p / U, (double)(n + 1)) / (n + 1);
        if (P(gas_content) != 0.0) {
            double Pa = P(p_atm) + p, pa = P(p_atm);
            if (Pa <= 0.0) return -INFINITY;
            V += P(gas_content) * (1.0 / pa - 1.0 / Pa - p / (pa * pa));
        }
    } else if (p > P(p_lo)) {
        double w = P(p_hi) - P(p_lo), u = (p - P(p_lo)) / w;
        double integ = u <= 1.0 ? u * u * u - 0.5 * u * u * u * u : 0.5 + (u - 1.0);
        V += (P(C_1s) - P(C_10)) * w * integ;
    }
    return V;
}

static double c2_law(const AmInstance *m, double xm) {
    if (xm <= 0.0) return P(C_20);
    return P(C_20) / (1.0 + (P(stiffening_ratio) - 1.0) * xm / P(x_full));
}

static double track_dp(const AmInstance *m, double q) {
    return (P(R_lam) + P(R_turb) * fabs(q)) * q;
}

#if AM_DECOUPLER
static double contact_force(const AmInstance *m, double x, double v) {
    double half, k, c, ds, d, f, s;
    if (!m->b[AM_IB_decoupler_caged]) return 0.0;
    half = 0.5 * P(gap);
    k = P(m_d) * pow(2.0 * M_PI * P(contact_frequency_hz), 2.0);
    c = 2.0 * P(contact_damping_ratio) * sqrt(k * P(m_d));
    ds = AM_DAMPING_RAMP * P(gap);
    if (x > half) {
        d = x - half;
        s = d / ds < 1.0 ? d / ds : 1.0;
        f = k * d + c * v * s;
        return f > 0.0 ? -f : 0.0;
    }
    if (x < -half) {
        d = -half - x;
        s = d / ds < 1.0 ? d / ds : 1.0;
        f = k * d - c * v * s;
        return f > 0.0 ? f : 0.0;
    }
    return 0.0;
}
#endif

/* ------------------------------------------------------------------ right-hand side and outputs */
static void rhs(const AmInstance *m, const double *z, double x, double xd, double *dz) {
    double p1 = z[0] * AM_UNIT_P1, V2 = z[1] * AM_UNIT_V2, q = z[2] * AM_UNIT_Q, xm = z[NX - 1] * AM_UNIT_XM;
    double p2 = V2 / c2_law(m, xm), qd = 0.0;
#if AM_DECOUPLER
    double xp = z[3] * AM_UNIT_XD, v = z[4] * AM_UNIT_VD;
    qd = P(A_d) * v;
    dz[3] = v / AM_UNIT_XD;
    dz[4] = (P(A_d) * (p1 - p2) - P(b_d) * v + contact_force(m, xp, v)) / P(m_d) / AM_UNIT_VD;
#endif
    dz[0] = (P(A_r) * xd - q - qd) / c1_law(m, p1) / AM_UNIT_P1;
    dz[1] = (q + qd) / AM_UNIT_V2;
    dz[2] = (p1 - p2 - track_dp(m, q)) / P(I_i) / AM_UNIT_Q;
    dz[NX - 1] = (x - xm) / P(mean_time_constant_s) / AM_UNIT_XM;
}

static void outputs(AmInstance *m) {
    const double *z = &m->r[AM_VR_X];
    double x = m->u_eff[0], xd = m->u_eff[1];
    double p1 = z[0] * AM_UNIT_P1, V2 = z[1] * AM_UNIT_V2, q = z[2] * AM_UNIT_Q, xm = z[NX - 1] * AM_UNIT_XM;
    double *y = &m->r[AM_VR_Y];
    int k = 0;
    y[k++] = P(k_r) * x + P(b_r) * xd + P(A_r) * p1;   /* F_T */
    y[k++] = p1;                                        /* p_1 */
    y[k++] = V2 / c2_law(m, xm);                        /* p_2 */
    y[k++] = q;                                         /* q_i */
#if AM_DECOUPLER
    y[k++] = P(A_d) * z[4] * AM_UNIT_VD;                /* q_d */
    y[k++] = z[3] * AM_UNIT_XD;                         /* x_d */
#endif
    y[k++] = xm;                                        /* x_m */
}

static int check_parameters(AmInstance *m) {
    int k;
    for (k = 0; k < AM_NP; k++) {
        double v = m->r[AM_VR_P + k];
        int bad = !isfinite(v) || (par_rules[k] == 1 && !(v > 0.0)) || (par_rules[k] == 2 && !(v >= 0.0)) ||
                  (par_rules[k] == 3 && !(v >= 1.0));
        if (bad) {
            static const char *const rule[4] = {"be finite", "be > 0", "be >= 0", "be >= 1"};
            am_log(m, fmi2Error, "logStatusError", "parameter %s = %g must %s", par_names[k], v, rule[par_rules[k]]);
            return 1;
        }
    }
    if (!(P(p_hi) > P(p_lo))) {
        am_log(m, fmi2Error, "logStatusError", "parameter p_hi = %g must exceed p_lo = %g", P(p_hi), P(p_lo));
        return 1;
    }
    if (!(P(integrator_rtol) < 0.1)) {
        am_log(m, fmi2Error, "logStatusError", "parameter integrator_rtol = %g must be < 0.1", P(integrator_rtol));
        return 1;
    }
    if (m->i[AM_II_vacuum_exponent] < 1 || m->i[AM_II_vacuum_exponent] % 2 == 0) {
        am_log(m, fmi2Error, "logStatusError", "parameter vacuum_exponent = %d must be odd and >= 1 (an even power "
               "would stiffen, not soften, below atmospheric pressure)", (int)m->i[AM_II_vacuum_exponent]);
        return 1;
    }
    return 0;
}

/* ------------------------------------------------------------------ model hooks */
const size_t am_model_workspace_size = sizeof(NonlinearWs);

/* Static gauge pressure at mean displacement x: V_1(p) + C_2(x) p = A_r x (monotone in p). */
static double equilibrium_pressure(const AmInstance *m, double x) {
    double C2 = c2_law(m, x), V = P(A_r) * x, lo, hi;
    int k;
    if (V == 0.0) return 0.0;
#define F(p) (v1_law(m, (p)) + C2 * (p) - V)
    lo = P(gas_content) != 0.0 ? -P(p_atm) * (1.0 - 1e-12) : -1e12;
    hi = 1e3;
    for (k = 0; k < 200 && F(hi) < 0.0; k++) hi *= 4.0;
    for (k = 0; k < 200 && F(lo) > 0.0; k++) lo *= 4.0;
    for (k = 0; k < 400 && hi - lo > 1e-12 * (fabs(lo) + fabs(hi)); k++) {
        double mid = 0.5 * (lo + hi);
        if (F(mid) < 0.0) lo = mid; else hi = mid;
    }
#undef F
    return 0.5 * (lo + hi);
}

int am_model_initialize(AmInstance *m) {
    NonlinearWs *w = (NonlinearWs *)m->ws;
    double x = m->u_eff[0], p;
    double *z = &m->r[AM_VR_X];
    if (check_parameters(m)) return 1;
    p = equilibrium_pressure(m, x);
    z[0] = p / AM_UNIT_P1;
    z[1] = c2_law(m, x) * p / AM_UNIT_V2;
    z[2] = 0.0;
#if AM_DECOUPLER
    z[3] = 0.0;
    z[4] = 0.0;
#endif
    z[NX - 1] = x / AM_UNIT_XM;
    w->h_next = 0.0;
    w->steps = w->rejected = 0;
    return 0;
}

int am_model_evaluate(AmInstance *m) {
    rhs(m, &m->r[AM_VR_X], m->u_eff[0], m->u_eff[1], &m->r[AM_VR_DX]);
    outputs(m);
    return 0;
}

/* ------------------------------------------------------------------ Dormand-Prince 5(4) */
static const double c_[7] = {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0, 1.0};
static const double a_[7][6] = {
    {0, 0, 0, 0, 0, 0},
    {1.0 / 5, 0, 0, 0, 0, 0},
    {3.0 / 40, 9.0 / 40, 0, 0, 0, 0},
    {44.0 / 45, -56.0 / 15, 32.0 / 9, 0, 0, 0},
    {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0, 0},
    {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656, 0},
    {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
/* error weights: 5th-order minus embedded 4th-order solution */
static const double e_[7] = {71.0 / 57600, 0, -71.0 / 16695, 71.0 / 1920, -17253.0 / 339200, 22.0 / 525, -1.0 / 40};

static void input_at(const AmInstance *m, double s, double *x, double *xd) {
    *x = m->r[AM_VR_U] + m->du[0] * s;
    *xd = m->r[AM_VR_U + 1] + m->du[1] * s;
}

static void f_at(const AmInstance *m, double s, const double *z, double *dz) {
    double x, xd;
    input_at(m, s, &x, &xd);
    rhs(m, z, x, xd, dz);
}

static double err_norm(const NonlinearWs *w, const double *z0, const double *z1, const double *e) {
    double s = 0.0;
    int i;
    for (i = 0; i < NX; i++) {
        double a = fabs(z0[i]) > fabs(z1[i]) ? fabs(z0[i]) : fabs(z1[i]);
        double r = e[i] / (w->atol + w->rtol * a);
        s += r * r;
    }
    return sqrt(s / NX);
}

/* Starting step (Hairer, Norsett & Wanner 1993, II.4). */
static double initial_step(const AmInstance *m, NonlinearWs *w, const double *z, const double *f0, double hmax) {
    double d0 = 0.0, d1 = 0.0, d2 = 0.0, h0, h1, f1[NX], z1[NX];
    int i;
    for (i = 0; i < NX; i++) {
        double sc = w->atol + w->rtol * fabs(z[i]);
        d0 += (z[i] / sc) * (z[i] / sc);
        d1 += (f0[i] / sc) * (f0[i] / sc);
    }
    d0 = sqrt(d0 / NX);
    d1 = sqrt(d1 / NX);
    h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    if (h0 > hmax) h0 = hmax;
    for (i = 0; i < NX; i++) z1[i] = z[i] + h0 * f0[i];
    f_at(m, h0, z1, f1);
    for (i = 0; i < NX; i++) {
        double sc = w->atol + w->rtol * fabs(z[i]);
        d2 += ((f1[i] - f0[i]) / sc) * ((f1[i] - f0[i]) / sc);
    }
    d2 = sqrt(d2 / NX) / h0;
    h1 = (d1 > d2 ? d1 : d2) <= 1e-15 ? (h0 * 1e-3 > 1e-6 ? h0 * 1e-3 : 1e-6) : pow(0.01 / (d1 > d2 ? d1 : d2), 0.2);
    return 100 * h0 < h1 ? 100 * h0 : h1;
}

int am_model_do_step(AmInstance *m, double t, double h) {
    NonlinearWs *w = (NonlinearWs *)m->ws;
    double *z = w->z, s = 0.0, hs, hmax = h;
    long n = 0;
    int i, j, last_rejected = 0;
    if (check_parameters(m)) return 1;
    if (m->tolerance_defined) {
        w->rtol = m->tolerance;
        w->atol = 1e-3 * m->tolerance;
    } else {
        w->rtol = P(integrator_rtol);
        w->atol = P(integrator_atol);
    }
    if (P(integrator_max_step) > 0.0 && P(integrator_max_step) < hmax) hmax = P(integrator_max_step);
    memcpy(z, &m->r[AM_VR_X], sizeof(double) * NX);
    f_at(m, 0.0, z, w->k[0]);
    hs = w->h_next > 0.0 ? w->h_next : initial_step(m, w, z, w->k[0], hmax);
    while (s < h) {
        double err, fac;
        if (hs > hmax) hs = hmax;
        if (s + hs > h || h - (s + hs) < 1e-12 * h) hs = h - s;   /* land on the communication point */
        if (++n > MAX_STEPS) {
            am_log(m, fmi2Error, "logStatusError", "doStep: more than %ld integrator steps in the step from t = %g s "
                   "(h = %g s); loosen integrator_rtol or check the parameters", MAX_STEPS, t, h);
            return 1;
        }
        for (j = 1; j < 7; j++) {
            for (i = 0; i < NX; i++) {
                double acc = z[i];
                int l;
                for (l = 0; l < j; l++) acc += hs * a_[j][l] * w->k[l][i];
                w->y[i] = acc;
            }
            f_at(m, s + c_[j] * hs, w->y, w->k[j]);
        }
        /* w->y is now the 5th-order solution (the last stage row equals the weights b) */
        for (i = 0; i < NX; i++) {
            double acc = 0.0;
            for (j = 0; j < 7; j++) acc += e_[j] * w->k[j][i];
            w->e[i] = hs * acc;
        }
        err = err_norm(w, z, w->y, w->e);
        if (!isfinite(err)) err = 1e10;
        if (err <= 1.0) {
            s += hs;
            memcpy(z, w->y, sizeof(double) * NX);
            memcpy(w->k[0], w->k[6], sizeof(double) * NX);   /* first same as last */
            w->steps++;
            fac = err > 0.0 ? 0.9 * pow(err, -0.2) : 5.0;
            if (fac > 5.0) fac = 5.0;
            if (last_rejected && fac > 1.0) fac = 1.0;
            if (h - s > 1e-12 * h) w->h_next = hs * fac;   /* a step shortened to land is no guide */
            last_rejected = 0;
        } else {
            w->rejected++;
            fac = 0.9 * pow(err, -0.2);
            if (fac < 0.2) fac = 0.2;
            last_rejected = 1;
            hs *= fac;
            if (hs < 1e-14 * (fabs(t) + h)) {
                am_log(m, fmi2Error, "logStatusError", "doStep: step size underflow at t = %.17g s", t + s);
                return 1;
            }
            continue;
        }
        hs = w->h_next > 0.0 ? w->h_next : hs * fac;
    }
    for (i = 0; i < NX; i++)
        if (!isfinite(z[i])) {
            am_log(m, fmi2Error, "logStatusError", "doStep: state %d is not finite at t = %g s", i, t + h);
            return 1;
        }
    memcpy(&m->r[AM_VR_X], z, sizeof(double) * NX);
    return 0;
}
