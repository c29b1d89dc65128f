/* The paper vehicle's hand-coded equations (src/hand_coded.rs) in C, for
 * the one figure the Rust benchmarks cannot give: what a C compiler makes
 * of the same arithmetic on this machine. Issue 6 quotes "about 65 ns per
 * evaluation" for hand-coded C; this file measures it.
 *
 *   gcc -O2 -o /tmp/hand_coded benches/support/hand_coded.c -lm && /tmp/hand_coded
 *   gcc -O3 -march=native -o /tmp/hand_coded benches/support/hand_coded.c -lm && /tmp/hand_coded
 *
 * It evaluates the state `profile_eval hand-coded` uses (the static
 * equilibrium at x = 0, y_B raised by 1 cm) and prints, per round of 4e6
 * evaluations, the checksum `cargo run --release --example profile_eval
 * hand-coded 4000000` prints: the two compute the same numbers. Not part
 * of the cargo build. Results in docs/performance.md. */
#include <math.h>
#include <stdio.h>
#include <time.h>

#define CHASSIS_MASS 1427.25
#define CHASSIS_INERTIA 6917.6
#define WHEEL_MASS 118.5
#define WHEEL_INERTIA 1.333
#define G 9.81
#define SPRING 2.764e5
#define TIRE_STIFFNESS 2.82e5
#define TIRE_DAMPING 925.0
#define RADIUS 0.6

/* Height and slope of the spec's bump at x. */
static inline void bump(double x, double *h, double *slope) {
    if (x >= 3.2 && x <= 4.4) {
        double w = 2.0 * M_PI / 1.2;
        *h = 0.05 * (1.0 - cos(w * (x - 3.2)));
        *slope = 0.05 * w * sin(w * (x - 3.2));
    } else {
        *h = 0.0;
        *slope = 0.0;
    }
}

/* x = [x_B, y_B, theta_B, d_2, d_3, and their rates]; as the Rust
 * `hand_coded::derivative`, line for line. */
__attribute__((noinline)) void derivative(const double *x, double *dx) {
    double xb = x[0], yb = x[1], theta = x[2], vx = x[5], vy = x[6], w = x[7];
    double s = sin(theta), c = cos(theta);
    double m[3][3] = {{CHASSIS_MASS, 0, 0}, {0, CHASSIS_MASS, 0}, {0, 0, CHASSIS_INERTIA}};
    double rhs[3] = {0, -CHASSIS_MASS * G, 0};
    double coupling[2][3], wheel_rhs[2];
    const double attachment_x[2] = {1.2, -1.6};
    for (int k = 0; k < 2; k++) {
        double d = x[3 + k], dd = x[8 + k];
        /* Wheel centre p = s + u d with u = (0, -1), chassis frame. */
        double px = attachment_x[k], py = -0.2 - d;
        double apx = c * px - s * py, apy = s * px + c * py;
        double aux = s, auy = -c;
        double cx = xb + apx, cy = yb + apy;
        double cvx = vx - w * apy + aux * dd, cvy = vy + w * apx + auy * dd;
        double h, slope;
        bump(cx, &h, &slope);
        double pen = RADIUS - (cy - h), pen_rate = slope * cvx - cvy;
        double tire = pen > 0 ? fmax(TIRE_STIFFNESS * pen + TIRE_DAMPING * pen_rate, 0.0) : 0.0;
        double dl = d - 0.5;
        double spring = fabs(dl) <= 0.15
            ? SPRING * dl
            : copysign(0.15 * SPRING + 3.0 * SPRING * (fabs(dl) - 0.15), dl);
        double damper = dd > 0 ? 1549.8 * dd : 4971.0 * dd;
        double fx = 0.0, fy = tire - WHEEL_MASS * G;
        /* Velocity products: -w^2 A p + 2 w d' E A u. */
        double bx = -w * w * apx - 2 * w * dd * auy, by = -w * w * apy + 2 * w * dd * aux;
        double eapx = -apy, eapy = apx;
        m[0][0] += WHEEL_MASS;
        m[1][1] += WHEEL_MASS;
        m[0][2] += WHEEL_MASS * eapx;
        m[2][0] += WHEEL_MASS * eapx;
        m[1][2] += WHEEL_MASS * eapy;
        m[2][1] += WHEEL_MASS * eapy;
        m[2][2] += WHEEL_MASS * (px * px + py * py) + WHEEL_INERTIA;
        double col[3] = {WHEEL_MASS * aux, WHEEL_MASS * auy, WHEEL_MASS * (eapx * aux + eapy * auy)};
        double gx = fx - WHEEL_MASS * bx, gy = fy - WHEEL_MASS * by;
        rhs[0] += gx;
        rhs[1] += gy;
        rhs[2] += eapx * gx + eapy * gy;
        double q_s = aux * gx + auy * gy - spring - damper;
        /* Schur complement: the wheel's freedom eliminated onto the chassis. */
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) m[i][j] -= col[i] * col[j] / WHEEL_MASS;
            rhs[i] -= col[i] * q_s / WHEEL_MASS;
            coupling[k][i] = col[i];
        }
        wheel_rhs[k] = q_s;
    }
    /* 3 x 3 LDL^T of the condensed chassis block. */
    double d0 = m[0][0], l10 = m[1][0] / d0, l20 = m[2][0] / d0;
    double d1 = m[1][1] - l10 * m[1][0];
    double l21 = (m[2][1] - l20 * m[1][0]) / d1;
    double d2 = m[2][2] - l20 * m[2][0] - l21 * l21 * d1;
    double y1 = rhs[1] - l10 * rhs[0], y2 = rhs[2] - l20 * rhs[0] - l21 * y1;
    double a2 = y2 / d2, a1 = y1 / d1 - l21 * a2, a0 = rhs[0] / d0 - l10 * a1 - l20 * a2;
    for (int i = 0; i < 5; i++) dx[i] = x[5 + i];
    dx[5] = a0;
    dx[6] = a1;
    dx[7] = a2;
    for (int k = 0; k < 2; k++)
        dx[8 + k] = (wheel_rhs[k] - coupling[k][0] * a0 - coupling[k][1] * a1 - coupling[k][2] * a2)
                    / WHEEL_MASS;
}

int main(void) {
    double x[10] = {0, 1.2446743780426228, -0.005207439335093176, 0.4709905880801608,
                    0.47835408391503964, 4, 0, 0, 0, 0};
    x[1] += 0.01;
    double dx[10];
    const long n = 4000000;
    for (int round = 0; round < 5; round++) {
        double sum = 0.0;
        struct timespec start, end;
        clock_gettime(CLOCK_MONOTONIC, &start);
        for (long i = 0; i < n; i++) {
            __asm__ volatile("" : : "r"(x) : "memory"); /* as black_box: x may have changed */
            derivative(x, dx);
            sum += dx[9];
        }
        clock_gettime(CLOCK_MONOTONIC, &end);
        double ns = (end.tv_sec - start.tv_sec) * 1e9 + (end.tv_nsec - start.tv_nsec);
        printf("%.1f ns per evaluation (checksum %.15e)\n", ns / n, sum);
    }
    return 0;
}
