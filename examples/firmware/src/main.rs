//! vibro-core on a Cortex-M3 without an FPU (soft-float binary64), run in QEMU.
//!
//! Prints `name decimal bits` lines over semihosting; `run.sh` compares them with the
//! host's (`cargo run --example embedded_reference`): the analytic values to 1e-14
//! relative, the Monte Carlo bit for bit (IEEE binary64 arithmetic is the same in
//! software; every transcendental function comes from `libm` on both sides).
#![no_std]
#![no_main]

use core::fmt::Write as _;
use cortex_m_rt::{entry, exception, ExceptionFrame};
use cortex_m_semihosting::{debug, hio};
use vibro_core::sim::{path_rng, run_path, Chatter, Schedule, Splitting, Ziggurat};
use vibro_core::{Averaged, LossModel, Params};

/// Fills the free stack with this word so that the high-water mark can be read back.
const PAINT: u32 = 0xA5A5_A5A5;

extern "C" {
    static mut __sheap: u32;
    static _stack_start: u32;
}

#[entry]
fn main() -> ! {
    let mut out = match hio::hstdout() {
        Ok(out) => out,
        Err(()) => {
            debug::exit(debug::EXIT_FAILURE);
            loop {
                cortex_m::asm::wfi();
            }
        }
    };
    let _ = writeln!(out, "# vibro-core on a Cortex-M3 (soft-float binary64)");
    let painted = paint_stack();
    let analytic = report_analytic(&mut out).is_ok();
    let analytic_stack = stack_used(painted);
    let painted = paint_stack();
    let monte_carlo = report_monte_carlo(&mut out).is_ok();
    let monte_carlo_stack = stack_used(painted);
    let _ = writeln!(
        out,
        "# stack bytes used: analytic {analytic_stack}, monte carlo {monte_carlo_stack}"
    );
    debug::exit(if analytic && monte_carlo {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

fn line(out: &mut impl core::fmt::Write, name: &str, value: f64) -> core::fmt::Result {
    writeln!(out, "{name} {value:e} {:016x}", value.to_bits())
}

/// The fixed inputs shared with the host reference (examples/embedded_reference.rs).
fn report_analytic(out: &mut impl core::fmt::Write) -> Result<(), ()> {
    let params = Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 0.01).map_err(|_| ())?;
    let model = Averaged::new(params, LossModel::Paper).map_err(|_| ())?;

    line(
        out,
        "pdf_energy_0.05",
        model.pdf_energy(0.05).map_err(|_| ())?,
    )
    .map_err(|_| ())?;
    line(
        out,
        "pdf_displacement_0.2",
        model.pdf_displacement(0.2).map_err(|_| ())?,
    )
    .map_err(|_| ())?;
    line(
        out,
        "pdf_velocity_-0.1",
        model.pdf_velocity(-0.1).map_err(|_| ())?,
    )
    .map_err(|_| ())?;
    let m = model.moments().map_err(|_| ())?;
    line(out, "mean_energy", m.mean_energy).map_err(|_| ())?;
    line(out, "mean_displacement", m.mean_displacement).map_err(|_| ())?;
    line(out, "velocity_variance", m.velocity_variance).map_err(|_| ())?;
    line(out, "impact_rate", m.impact_rate).map_err(|_| ())?;
    let corrected = Averaged::new(params, LossModel::CORRECTED).map_err(|_| ())?;
    let m = corrected.moments().map_err(|_| ())?;
    line(out, "corrected_mean_energy", m.mean_energy).map_err(|_| ())
}

fn report_monte_carlo(out: &mut impl core::fmt::Write) -> Result<(), ()> {
    let params = Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 0.01).map_err(|_| ())?;
    let scheme = Splitting::new(&params, 0.01, Chatter::default()).map_err(|_| ())?;
    let schedule = Schedule::new(0.01, 10.0, 100.0, 4).map_err(|_| ())?;
    let mut rng = path_rng(7, 0);
    let s = run_path(
        &scheme,
        &params,
        &Ziggurat::new(),
        &mut rng,
        &schedule,
        &mut (),
    )
    .map_err(|_| ())?;
    line(out, "mc_mean_energy", s.mean_energy()).map_err(|_| ())?;
    line(out, "mc_velocity_variance", s.velocity_variance()).map_err(|_| ())?;
    writeln!(out, "mc_impacts {}", s.impacts).map_err(|_| ())?;
    writeln!(out, "mc_steps {}", s.steps).map_err(|_| ())
}

/// Paints the stack between the end of static data and the current stack pointer.
fn paint_stack() -> usize {
    let sp = cortex_m::register::msp::read() as usize;
    // __sheap is the first free address after .bss/.data (cortex-m-rt's linker
    // script); everything from it up to a margin below the current stack pointer is
    // unused RAM that nothing else references yet.
    let bottom = core::ptr::addr_of_mut!(__sheap) as usize;
    let top = sp - 64;
    let mut p = bottom;
    while p < top {
        // SAFETY: p lies in the unused RAM range described above and is word aligned.
        unsafe { core::ptr::write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
    bottom
}

/// Bytes of stack ever used: from the top of RAM down to the lowest overwritten word.
fn stack_used(bottom: usize) -> usize {
    // _stack_start is the initial stack pointer (the top of RAM) from the linker.
    let start = core::ptr::addr_of!(_stack_start) as usize;
    let mut p = bottom;
    // SAFETY: reads words of RAM between the heap start and the stack top.
    while p < start && unsafe { core::ptr::read_volatile(p as *const u32) } == PAINT {
        p += 4;
    }
    start - p
}

/// A fault (e.g. a stack overflow) ends the run with a failure instead of a hang.
#[exception]
unsafe fn HardFault(_: &ExceptionFrame) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
