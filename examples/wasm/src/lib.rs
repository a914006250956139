//! vibro-core for JavaScript: a C ABI of plain `f64`s, no allocator, no bindgen.
//!
//! Call `vibro_set_model(a, b, c, f, r, eps)` once (returns 0, or a negative error
//! code), then any of the evaluations; `vibro_set_stops(stop, upper_stop, upper_r)`
//! after it moves the stops (NaN: no such stop), for the Monte Carlo (the averaged
//! densities are the paper's scene's alone, and return -1 for another). `vibro_set_theory(k)` before it picks the loss
//! model (0 paper, the default; 1 ivanov, 2 energy, 3 sawtooth, 4 jump, 5 corrected). A density that cannot be evaluated returns
//! `-1` (densities are never negative), never NaN. Grids are written to a static
//! buffer whose address `vibro_fill_grid` returns (read it as a `Float64Array`).
#![no_std]

use core::cell::UnsafeCell;
use vibro_core::sim::impact::{for_walls, ForWalls, Walls};
use vibro_core::sim::{path_rng, run_path, Chatter, Schedule, Splitting, Ziggurat};
use vibro_core::{Averaged, LossModel, Params, Statistic};

/// Largest grid `vibro_fill_grid` writes.
const GRID_CAPACITY: usize = 2048;

/// Module state. WebAssembly here is single-threaded: nothing can touch a cell while
/// an exported function is running, which is what makes the `Sync` claim sound.
struct Cell<T>(UnsafeCell<T>);
// SAFETY: wasm32-unknown-unknown without threads runs one call at a time.
unsafe impl<T> Sync for Cell<T> {}

static MODEL: Cell<Option<Averaged>> = Cell(UnsafeCell::new(None));
/// The scene the Monte Carlo runs: the model's, with its stops as last set.
static SCENE: Cell<Option<Params>> = Cell(UnsafeCell::new(None));
static THEORY: Cell<LossModel> = Cell(UnsafeCell::new(LossModel::Paper));

/// Picks the loss model of the next `vibro_set_model`: 0 paper, 1 ivanov, 2 energy,
/// 3 sawtooth, 4 jump, 5 `corrected`, 6 linear-exact, 7 calibrated (a fixed ABI: new
/// models get new numbers). 0 on success, -1 else.
#[no_mangle]
pub extern "C" fn vibro_set_theory(which: i32) -> i32 {
    let theory = match which {
        0 => LossModel::Paper,
        1 => LossModel::Ivanov,
        2 => LossModel::EnergyJump,
        3 => LossModel::Sawtooth,
        4 => LossModel::Jump,
        5 => LossModel::CORRECTED,
        6 => LossModel::LinearExact,
        7 => LossModel::Calibrated,
        _ => return -1,
    };
    // SAFETY: single-threaded (see `Cell`); nothing else holds a reference to it.
    unsafe { *THEORY.0.get() = theory };
    0
}
static GRID: Cell<[f64; GRID_CAPACITY]> = Cell(UnsafeCell::new([0.0; GRID_CAPACITY]));

fn model() -> Option<&'static Averaged> {
    // SAFETY: single-threaded (see `Cell`); the reference does not outlive the call
    // that uses it, and `vibro_set_model` is the only writer.
    unsafe { (*MODEL.0.get()).as_ref() }
}

/// Sets the model; 0 on success, -1 for invalid parameters, -2 without a stationary law.
#[no_mangle]
pub extern "C" fn vibro_set_model(a: f64, b: f64, c: f64, f: f64, r: f64, eps: f64) -> i32 {
    let params = match Params::new(a, b, c, f, r, eps) {
        Ok(p) => p,
        Err(_) => return -1,
    };
    // SAFETY: single-threaded (see `Cell`); `vibro_set_theory` is the only writer.
    let theory = unsafe { *THEORY.0.get() };
    // SAFETY: single-threaded (see `Cell`); no reference to the scene is alive.
    unsafe { *SCENE.0.get() = Some(params) };
    match Averaged::new(params, theory) {
        Ok(m) => {
            // SAFETY: single-threaded (see `Cell`); no reference from `model()` is alive.
            unsafe { *MODEL.0.get() = Some(m) };
            0
        }
        Err(_) => -2,
    }
}

/// Moves the stops of the set model: the lower one to `stop`, an upper one to
/// `upper_stop` with restitution `upper_r` (NaN for any: no such stop, the upper `r`
/// the model's). 0 on success, -1 for invalid stops or no model set, -3 where the
/// averaged theory does not treat the scene (its densities then return -1; the Monte
/// Carlo runs it).
#[no_mangle]
pub extern "C" fn vibro_set_stops(stop: f64, upper_stop: f64, upper_r: f64) -> i32 {
    let given = |x: f64| (!x.is_nan()).then_some(x);
    let Some(base) = model().map(|m| *m.params()).or_else(scene) else {
        return -1;
    };
    let Ok(params) = base.with_stops(given(stop), given(upper_stop), given(upper_r)) else {
        return -1;
    };
    // SAFETY: single-threaded (see `Cell`); no reference to the scene is alive.
    unsafe { *SCENE.0.get() = Some(params) };
    if params.is_paper_scene() {
        return 0;
    }
    // SAFETY: single-threaded (see `Cell`); no reference from `model()` is alive.
    unsafe { *MODEL.0.get() = None };
    -3
}

fn scene() -> Option<Params> {
    // SAFETY: single-threaded (see `Cell`); a copy is returned.
    unsafe { *SCENE.0.get() }
}

fn or_minus_one(value: Option<Result<f64, vibro_core::Error>>) -> f64 {
    match value {
        Some(Ok(v)) => v,
        _ => -1.0,
    }
}

/// `p(H)`.
#[no_mangle]
pub extern "C" fn vibro_pdf_energy(h: f64) -> f64 {
    or_minus_one(model().map(|m| m.pdf_energy(h)))
}

/// `p_X1(x1)`.
#[no_mangle]
pub extern "C" fn vibro_pdf_displacement(x: f64) -> f64 {
    or_minus_one(model().map(|m| m.pdf_displacement(x)))
}

/// `p_X2(x2)`.
#[no_mangle]
pub extern "C" fn vibro_pdf_velocity(v: f64) -> f64 {
    or_minus_one(model().map(|m| m.pdf_velocity(v)))
}

/// Moment `which`: 0 mean energy, 1 mean displacement, 2 velocity variance, 3 impact rate.
#[no_mangle]
pub extern "C" fn vibro_moment(which: i32) -> f64 {
    let statistic = match which {
        0 => Statistic::MeanEnergy,
        1 => Statistic::MeanDisplacement,
        2 => Statistic::VelocityVariance,
        3 => Statistic::ImpactRate,
        _ => return -1.0,
    };
    match model().map(|m| m.statistic(statistic)) {
        Some(Ok(Some(value))) => value,
        _ => -1.0,
    }
}

/// Fills `n` points of density `kind` (0 energy, 1 displacement, 2 velocity) on
/// `[0, x_max]` (velocity: `[-x_max, x_max]`) and returns the buffer's address, or 0.
#[no_mangle]
pub extern "C" fn vibro_fill_grid(kind: i32, x_max: f64, n: usize) -> *const f64 {
    let Some(m) = model() else {
        return core::ptr::null();
    };
    let valid = (2..=GRID_CAPACITY).contains(&n) && x_max > 0.0 && x_max.is_finite();
    if !valid {
        return core::ptr::null();
    }
    let lo = if kind == 2 { -x_max } else { 0.0 };
    // SAFETY: single-threaded (see `Cell`); JS reads the buffer only after we return.
    let grid = unsafe { &mut *GRID.0.get() };
    for (i, slot) in grid[..n].iter_mut().enumerate() {
        let x = lo + (x_max - lo) * i as f64 / (n - 1) as f64;
        let p = match kind {
            0 => m.pdf_energy(x),
            1 => m.pdf_displacement(x),
            _ => m.pdf_velocity(x),
        };
        *slot = p.unwrap_or(-1.0);
    }
    grid.as_ptr()
}

/// One splitting path of the set scene: burn-in `burn`, sampling `time`, step `dt`,
/// path 0 of `seed`. `which`: 0 mean energy, 1 mean squared velocity, 2 impacts, 3
/// steps, 4 mean displacement.
#[no_mangle]
pub extern "C" fn vibro_simulate(dt: f64, burn: f64, time: f64, seed: f64, which: i32) -> f64 {
    let Some(params) = scene() else { return -1.0 };
    for_walls(
        params.stops(),
        Path {
            params,
            dt,
            burn,
            time,
            seed,
            which,
        },
    )
}

/// One path of [`vibro_simulate`], for the shape of the scene's stops.
struct Path {
    params: Params,
    dt: f64,
    burn: f64,
    time: f64,
    seed: f64,
    which: i32,
}

impl ForWalls for Path {
    type Output = f64;
    fn run<W: Walls + 'static>(self) -> f64 {
        let Path {
            params,
            dt,
            burn,
            time,
            seed,
            which,
        } = self;
        let (Ok(scheme), Ok(schedule)) = (
            Splitting::<W>::with_walls(&params, dt, Chatter::default()),
            Schedule::new(dt, burn, time, 4),
        ) else {
            return -1.0;
        };
        let mut rng = path_rng(seed as u64, 0);
        match run_path(
            &scheme,
            &params,
            &Ziggurat::new(),
            &mut rng,
            &schedule,
            &mut (),
        ) {
            Ok(s) => match which {
                0 => s.mean_energy(),
                1 => s.velocity_variance(),
                2 => s.impacts as f64,
                4 => s.mean(Statistic::MeanDisplacement).unwrap_or(-1.0),
                _ => s.steps as f64,
            },
            Err(_) => -1.0,
        }
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // Nothing here panics on any input (the core has no panics on user values); should
    // one happen, trap in WebAssembly and halt elsewhere.
    #[cfg(target_arch = "wasm32")]
    core::arch::wasm32::unreachable();
    #[cfg(not(target_arch = "wasm32"))]
    loop {
        core::hint::spin_loop();
    }
}
