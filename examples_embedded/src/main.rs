//! mgp-core on a bare-metal Cortex-M, and the same code on the host.
//!
//! Built for `thumbv7em-none-eabihf` this is a firmware for QEMU's `mps2-an386` (Cortex-M4)
//! and `mps2-an500` (Cortex-M7) boards: it plans the tasks of `scenes/default.toml` in a
//! `static` block ([`cell`]) and prints every configuration as `f64` bits over semihosting,
//! then the figures (lines starting with `#`): per entry point the peak stack (measured by
//! painting the stack before the call and finding the lowest word overwritten) and the
//! instructions (QEMU's `-icount shift=0` makes one instruction one nanosecond of virtual
//! time, which the SysTick counts; the instructions per tick are calibrated on a loop of known
//! length, 40 at the boards' 25 MHz). Built for
//! the host it prints the same configuration lines; `run.sh` compares the two.

#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

mod cell;

use mgp_core::collision::FreeTest;
use mgp_core::kinematics::Joints;
use mgp_core::scene::RobotParts;

/// The search block: 64 KiB (the default scene's tasks use about 22 KB of it).
const BLOCK_WORDS: usize = 8192;
/// Room for a found path.
const PATH_LEN: usize = 256;

#[cfg(target_os = "none")]
mod firmware {
    use super::cell::{self, Board, Entry, Memory};
    use super::*;
    use core::cell::UnsafeCell;
    use core::fmt::Write as _;
    use core::mem::MaybeUninit;
    use core::sync::atomic::{AtomicU32, Ordering};
    use cortex_m::peripheral::syst::SystClkSource;
    use cortex_m_rt::{entry, exception};
    use cortex_m_semihosting::{debug, hio};

    /// A `static` the single thread of this firmware hands out once.
    struct Static<T>(UnsafeCell<T>);
    // SAFETY: one thread, no interrupt touches these.
    unsafe impl<T> Sync for Static<T> {}

    static BLOCK: Static<[u64; BLOCK_WORDS]> = Static(UnsafeCell::new([0; BLOCK_WORDS]));
    // All zeros is a valid `Joints` (no joints): the paths stay in `.bss`, like the block.
    static PATH: Static<MaybeUninit<[Joints; PATH_LEN]>> =
        Static(UnsafeCell::new(MaybeUninit::zeroed()));
    static SMOOTHED: Static<MaybeUninit<[Joints; PATH_LEN]>> =
        Static(UnsafeCell::new(MaybeUninit::zeroed()));
    /// The robot's collision storage, filled in place by `RobotParts::fill`. All zeros (in
    /// `.bss`, not 140 KB of `.data` in flash as `RobotParts::empty()` would be: its unused
    /// nodes are not zero) is a valid empty value: no objects, nodes of plain numbers that
    /// the class rebuilds.
    static PARTS: Static<MaybeUninit<RobotParts<'static>>> =
        Static(UnsafeCell::new(MaybeUninit::zeroed()));
    static ROBOT: Static<Option<mgp_core::robot::Robot<'static>>> = Static(UnsafeCell::new(None));
    /// The free test (33 KB), made once and filled in place for every scene.
    static TEST: Static<MaybeUninit<FreeTest>> = Static(UnsafeCell::new(MaybeUninit::uninit()));

    /// SysTick wraps (every 2^24 ticks).
    static WRAPS: AtomicU32 = AtomicU32::new(0);

    #[exception]
    fn SysTick() {
        WRAPS.fetch_add(1, Ordering::Relaxed);
    }

    /// Ticks since the counter started (25 MHz).
    fn ticks() -> u64 {
        loop {
            let w = WRAPS.load(Ordering::Relaxed);
            let c = cortex_m::peripheral::SYST::get_current();
            if WRAPS.load(Ordering::Relaxed) == w {
                return (u64::from(w) << 24) + u64::from(0x00FF_FFFF - c);
            }
        }
    }

    /// Instructions per SysTick tick, calibrated at start ([`calibrate`]): 40 at
    /// `-icount shift=0` (1 ns each) and the boards' 25 MHz.
    static INSNS_PER_TICK: AtomicU32 = AtomicU32::new(40);

    /// Times a loop of a known number of instructions (`subs`, `bne`: two per turn) and sets
    /// [`INSNS_PER_TICK`] from it, so the counts hold whatever the board's SysTick clock.
    fn calibrate() {
        const TURNS: u32 = 1 << 21;
        let t0 = ticks();
        // SAFETY: a register countdown, no memory touched.
        unsafe {
            core::arch::asm!("1:", "subs {0}, {0}, #1", "bne 1b", inout(reg) TURNS => _,
                options(nomem, nostack));
        }
        let t = (ticks() - t0).max(1);
        let rate = (2 * u64::from(TURNS) + t / 2) / t;
        INSNS_PER_TICK.store(rate as u32, Ordering::Relaxed);
    }

    /// Instructions in `t` ticks.
    fn insns(t: u64) -> u64 {
        t * u64::from(INSNS_PER_TICK.load(Ordering::Relaxed))
    }
    /// The stack paint.
    const PAINT: u32 = 0x5AA5_C33C;
    /// How far below the current stack pointer the paint reaches.
    const PAINT_DEPTH: usize = 256 * 1024;

    unsafe extern "C" {
        static mut __sheap: u32;
    }

    /// Paints the stack from `PAINT_DEPTH` below the stack pointer (at most down to the end
    /// of the statics) up to a little below it; returns the stack pointer and the lowest
    /// painted address.
    #[inline(never)]
    fn paint() -> (usize, usize) {
        let sp = cortex_m::register::msp::read() as usize;
        let floor = (&raw const __sheap) as usize;
        let lo = sp.saturating_sub(PAINT_DEPTH).max(floor + 64) & !3;
        // Leave this function's own frame alone.
        let hi = sp - 256;
        let mut a = lo;
        while a < hi {
            // SAFETY: unused stack memory between the statics and the live frames.
            unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
            a += 4;
        }
        (sp, lo)
    }

    /// The lowest address at or above `lo` whose paint was overwritten.
    #[inline(never)]
    fn lowest_touched(lo: usize, sp: usize) -> usize {
        let mut a = lo;
        // SAFETY: reads of the painted region.
        while a < sp && unsafe { core::ptr::read_volatile(a as *const u32) } == PAINT {
            a += 4;
        }
        a
    }

    #[derive(Clone, Copy, Default)]
    struct Figure {
        calls: u32,
        stack: usize,
        first_insns: u64,
        insns: u64,
    }

    struct Qemu {
        out: hio::HostStream,
        figures: [Figure; Entry::ALL.len()],
        /// The top of the stack (the reset value of the stack pointer).
        top: usize,
        /// The deepest stack seen in any entry, from the top.
        peak: usize,
    }

    impl Board for Qemu {
        fn line(&mut self, args: core::fmt::Arguments<'_>) {
            let _ = self.out.write_fmt(args);
            let _ = self.out.write_str("\n");
        }

        fn measure<R>(&mut self, e: Entry, f: impl FnOnce() -> R) -> R {
            let (sp, lo) = paint();
            let t0 = ticks();
            let r = f();
            let t = ticks() - t0;
            let low = lowest_touched(lo, sp);
            let fig = &mut self.figures[e as usize];
            if fig.calls == 0 {
                fig.first_insns = insns(t);
            }
            fig.calls += 1;
            fig.insns += insns(t);
            fig.stack = fig.stack.max(sp - low);
            self.peak = self.peak.max(self.top - low);
            r
        }
    }

    unsafe extern "C" {
        static __stext: u32;
        static __etext: u32;
        static __sidata: u32;
        static __srodata: u32;
        static __erodata: u32;
        static __sdata: u32;
        static __edata: u32;
        static __sbss: u32;
        static __ebss: u32;
        static _stack_start: u32;
    }

    #[entry]
    fn main() -> ! {
        let mut cp = cortex_m::Peripherals::take().unwrap();
        cp.SYST.set_clock_source(SystClkSource::Core);
        cp.SYST.set_reload(0x00FF_FFFF);
        cp.SYST.clear_current();
        cp.SYST.enable_interrupt();
        cp.SYST.enable_counter();
        let Ok(out) = hio::hstdout() else {
            debug::exit(debug::EXIT_FAILURE);
            loop {
                cortex_m::asm::wfi();
            }
        };
        let mut board = Qemu {
            out,
            figures: [Figure::default(); Entry::ALL.len()],
            top: (&raw const _stack_start) as usize,
            peak: 0,
        };
        calibrate();
        let t0 = ticks();
        // SAFETY: each static is borrowed once, here, for the rest of the program.
        let (robot, test, parts, block, path, smoothed) = unsafe {
            (
                &mut *ROBOT.0.get(),
                &mut *TEST.0.get(),
                (*PARTS.0.get()).assume_init_mut(),
                &mut *BLOCK.0.get(),
                (*PATH.0.get()).assume_init_mut(),
                (*SMOOTHED.0.get()).assume_init_mut(),
            )
        };
        let made = board.measure(Entry::Cell, cell::robot);
        let robot: &'static _ = match made {
            Ok(r) => robot.insert(r),
            Err(e) => fail(&mut board, e),
        };
        let test = board.measure(Entry::Cell, || empty_test(test));
        let mem = Memory {
            block: &mut block[..],
            path: &mut path[..],
            smoothed: &mut smoothed[..],
            parts,
            test,
        };
        let r = cell::run(&mut board, robot, mem);
        let total = insns(ticks() - t0);
        let (found, used) = match r {
            Ok(x) => x,
            Err(e) => fail(&mut board, e),
        };
        let f = board.figures;
        let addr = |s: &u32| core::ptr::from_ref(s) as usize;
        // SAFETY: linker symbols, only their addresses are taken.
        let (flash, text, rodata, data, bss) = unsafe {
            (
                // The image: vectors, text, read-only data, then the initial values of `.data`.
                addr(&__sidata) + addr(&__edata) - addr(&__sdata),
                addr(&__etext) - addr(&__stext),
                addr(&__erodata) - addr(&__srodata),
                addr(&__edata) - addr(&__sdata),
                addr(&__ebss) - addr(&__sbss),
            )
        };
        board.line(format_args!("# found {found} of 3"));
        board.line(format_args!(
            "# flash {flash} B (text {text}, rodata {rodata}, data {data})"
        ));
        board.line(format_args!(
            "# ram {} B static (data {data} + bss {bss}; block {} B, RobotParts {} B, paths {} B)",
            data + bss,
            BLOCK_WORDS * 8,
            size_of::<RobotParts<'static>>(),
            2 * PATH_LEN * size_of::<Joints>()
        ));
        board.line(format_args!(
            "# sizes: RobotParts {} B, Scene {} B, FreeTest {} B, Robot {} B",
            size_of::<RobotParts<'static>>(),
            size_of::<mgp_core::scene::Scene<'static, 'static, 'static>>(),
            size_of::<mgp_core::collision::FreeTest>(),
            size_of::<mgp_core::robot::Robot<'static>>()
        ));
        board.line(format_args!(
            "# block {} B used of {} B",
            used,
            BLOCK_WORDS * 8
        ));
        let startup = f[Entry::Cell as usize].insns
            + f[Entry::PartsFill as usize].first_insns
            + f[Entry::SceneNew as usize].first_insns
            + f[Entry::FreeTestFill as usize].first_insns;
        board.line(format_args!(
            "# start-up {startup} instructions (robot, cell, discretization, first scene and free test)"
        ));
        board.line(format_args!(
            "# total {total} instructions ({} per SysTick tick)",
            INSNS_PER_TICK.load(Ordering::Relaxed)
        ));
        for e in Entry::ALL {
            let x = f[e as usize];
            if x.calls == 0 {
                continue;
            }
            board.line(format_args!(
                "# entry {}: stack {} B, {} calls, {} instructions (first {})",
                e.name(),
                x.stack,
                x.calls,
                x.insns,
                x.first_insns
            ));
        }
        let peak = board.peak;
        board.line(format_args!(
            "# peak stack {peak} B (the whole program, from the top of RAM)"
        ));
        debug::exit(debug::EXIT_SUCCESS);
        loop {
            cortex_m::asm::wfi();
        }
    }

    /// An empty free test in `slot` (out of line: its temporaries stay out of `main`'s frame).
    #[inline(never)]
    fn empty_test(slot: &'static mut MaybeUninit<FreeTest>) -> &'static mut FreeTest {
        slot.write(FreeTest::empty())
    }

    fn fail(board: &mut Qemu, e: &str) -> ! {
        board.line(format_args!("error: {e}"));
        debug::exit(debug::EXIT_FAILURE);
        loop {
            cortex_m::asm::wfi();
        }
    }

    #[panic_handler]
    fn panic(info: &core::panic::PanicInfo<'_>) -> ! {
        if let Ok(mut out) = hio::hstderr() {
            let _ = writeln!(out, "panic: {info}");
        }
        debug::exit(debug::EXIT_FAILURE);
        loop {
            cortex_m::asm::wfi();
        }
    }
}

#[cfg(not(target_os = "none"))]
fn main() -> std::process::ExitCode {
    use cell::{Board, Entry, Memory};

    struct Host;
    impl Board for Host {
        fn line(&mut self, args: core::fmt::Arguments<'_>) {
            println!("{args}");
        }
        fn measure<R>(&mut self, _: Entry, f: impl FnOnce() -> R) -> R {
            f()
        }
    }

    let run = || -> Result<usize, &'static str> {
        let robot = cell::robot()?;
        let mut parts = Box::new(RobotParts::empty());
        let mut block = vec![0u64; BLOCK_WORDS];
        let mut path = vec![Joints::zeros(6); PATH_LEN];
        let mut smoothed = vec![Joints::zeros(6); PATH_LEN];
        let mut test = Box::new(FreeTest::empty());
        let mem = Memory {
            block: &mut block,
            path: &mut path,
            smoothed: &mut smoothed,
            parts: &mut parts,
            test: &mut test,
        };
        let (found, used) = cell::run(&mut Host, &robot, mem)?;
        println!("# found {found} of 3");
        println!("# block {used} B used of {} B", BLOCK_WORDS * 8);
        Ok(found)
    };
    match run() {
        Ok(3) => std::process::ExitCode::SUCCESS,
        Ok(_) => std::process::ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
