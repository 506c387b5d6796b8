//! The no_std canary: the §6.2 controller on the closed-form PUMA for a few hundred samples,
//! with a fault model and a fractional operator stepped directly, on a bare-metal target.
//! A bump allocator over a static buffer serves the construction-time allocations.

#![no_std]
#![no_main]

use core::alloc::{GlobalAlloc, Layout};
use core::cell::UnsafeCell;
use core::sync::atomic::{AtomicUsize, Ordering};

use faults::{ActuatorFault, FaultEffect, FaultSet, JointFault, TimeProfile};
use fracal::{Operation, OperatorSpec, StreamingOperator};
use robodyn::models::Puma560AkbExplicit;
use robodyn::{Manipulator, Vector};
use smc_ftc::Controller;
use smc_ftc::fonftsm::{FonftsmConfig, FonftsmFtc};
use smc_ftc::reference::{PaperTrajectory3, Trajectory};

const HEAP: usize = 256 * 1024;

struct Bump {
    heap: UnsafeCell<[u8; HEAP]>,
    next: AtomicUsize,
}

// One core, no threads: the atomic offset is the only shared state.
unsafe impl Sync for Bump {}

unsafe impl GlobalAlloc for Bump {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let mut start = self.next.load(Ordering::Relaxed);
        loop {
            let aligned = (start + layout.align() - 1) & !(layout.align() - 1);
            let end = aligned + layout.size();
            if end > HEAP {
                return core::ptr::null_mut();
            }
            match self
                .next
                .compare_exchange(start, end, Ordering::Relaxed, Ordering::Relaxed)
            {
                Ok(_) => return unsafe { (self.heap.get() as *mut u8).add(aligned) },
                Err(now) => start = now,
            }
        }
    }
    unsafe fn dealloc(&self, _: *mut u8, _: Layout) {}
}

#[global_allocator]
static ALLOCATOR: Bump = Bump {
    heap: UnsafeCell::new([0; HEAP]),
    next: AtomicUsize::new(0),
};

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {}
}

/// The result, kept where a debugger can read it.
#[unsafe(no_mangle)]
static mut RESULT: [f64; 4] = [0.0; 4];

fn run() -> Option<[f64; 4]> {
    let ts = 1e-3;
    let arm = Puma560AkbExplicit::new();
    let mut config = FonftsmConfig::paper_section_6_2(0.1);
    // A short SOE horizon keeps the heap small.
    config.backend = fracal::Backend::Soe {
        tolerance: 1e-9,
        window: 16,
        horizon: 10_000,
    };
    let mut ctrl = FonftsmFtc::<_, 3>::new(config, arm, ts).ok()?;
    let traj = PaperTrajectory3::default();
    let faults = FaultSet::new(
        3,
        alloc::vec![JointFault {
            joint: 2,
            profile: TimeProfile::Abrupt { onset: 0.1 },
            effect: FaultEffect::Bias { bias: 1.0 },
        }],
    )
    .ok()?;
    // Euler integration of the plant: enough to exercise every call.
    let mut q = Vector::<3>::zeros();
    let mut qd = Vector::<3>::zeros();
    let mut tau = Vector::<3>::zeros();
    for k in 0..300u64 {
        let t = k as f64 * ts;
        let r = traj.sample(t);
        tau = ctrl.control(k, &q, &qd, &r).ok()?;
        let mut g = [0.0; 3];
        faults
            .fault_torque(t, q.as_slice(), qd.as_slice(), tau.as_slice(), &mut g)
            .ok()?;
        let applied = tau + Vector::<3>::from_column_slice(&g);
        let qdd = arm.forward_dynamics(&q, &qd, &applied).ok()?;
        qd += qdd * ts;
        q += qd * ts;
    }
    let mut op = OperatorSpec::new(Operation::Integral(0.5), ts, 1)
        .with_backend(fracal::Backend::ShortMemory { window: 32 })
        .build()
        .ok()?;
    let mut y = [0.0];
    for k in 0..100 {
        op.step(&[k as f64 * ts], &mut y).ok()?;
    }
    let ml = fracal::mittag_leffler_real(0.5, 1.0, -1.0).ok()?;
    Some([tau[0], q[1], y[0], ml])
}

extern crate alloc;

/// The entry point (no runtime: a debugger or a test harness calls it).
#[unsafe(no_mangle)]
pub extern "C" fn _start() -> ! {
    let out = run().unwrap_or([f64::NAN; 4]);
    // SAFETY: single-threaded, written once.
    unsafe {
        core::ptr::write_volatile(core::ptr::addr_of_mut!(RESULT), out);
    }
    loop {}
}
