/* C prototypes of examples/wasm/src/lib.rs: the same functions serve JavaScript (the
 * WebAssembly exports) and C (build the crate as a staticlib for your target:
 * cargo build --release --target thumbv7em-none-eabihf, with crate-type "staticlib").
 * Densities return -1 when they cannot be evaluated, never NaN. */
#ifndef VIBRO_H
#define VIBRO_H
#include <stddef.h>
#include <stdint.h>

/* 0 on success, -1 for invalid parameters, -2 without a stationary density. */
int32_t vibro_set_theory(int32_t which); /* 0 paper (default) ... 4 jump, 5 corrected, 6 linear-exact, 7 calibrated; 0 or -1 */
int32_t vibro_set_model(double a, double b, double c, double f, double r, double eps);
/* After vibro_set_model: the lower stop at stop, an upper one at upper_stop with
 * restitution upper_r (NaN for any: none; the upper r the model's). 0, -1 invalid,
 * -3 where the averaged densities do not apply (they return -1; vibro_simulate runs). */
int32_t vibro_set_stops(double stop, double upper_stop, double upper_r);
double vibro_pdf_energy(double h);
double vibro_pdf_displacement(double x1);
double vibro_pdf_velocity(double x2);
/* 0 mean energy, 1 mean displacement, 2 velocity variance, 3 impact rate. */
double vibro_moment(int32_t which);
/* kind 0 energy, 1 displacement, 2 velocity; returns a static buffer of n values or NULL. */
const double *vibro_fill_grid(int32_t kind, double x_max, size_t n);
/* One splitting path of the scene: which 0 mean energy, 1 mean squared velocity, 2 impacts,
 * 3 steps, 4 mean displacement. */
double vibro_simulate(double dt, double burn, double time, double seed, int32_t which);

#endif
