//! vibro-core on a Cortex-M3 without an FPU (soft-float binary64), run in QEMU.
//!
//! Prints the `name decimal bits` lines of `vibro-reference` over semihosting; `run.sh`
//! compares them with the host's (`cargo run --example embedded_reference`): every value
//! bit for bit (IEEE binary64 arithmetic is the same in software; every transcendental
//! function comes from `libm` on both sides).
#![no_std]
#![no_main]

use core::fmt::Write as _;
use cortex_m_rt::{entry, exception, ExceptionFrame};
use cortex_m_semihosting::{debug, hio};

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
    let analytic = vibro_reference::analytic(&mut out).is_ok();
    let analytic_stack = stack_used(painted);
    let painted = paint_stack();
    let monte_carlo = vibro_reference::monte_carlo(&mut out).is_ok();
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
