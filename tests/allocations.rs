//! The render path allocates nothing once warm: a window renders frame after frame into the
//! same buffers with the same compiled scene, its camera moving, and a frame must not cost the
//! allocator (a per-frame allocation is a lock, a page fault, fragmentation over hours). A tree
//! that changes is compiled again, which allocates: that is not a warm frame.

use glam::{DQuat, DVec3};
use octomarch::{ColorOrder, Frame, Prepared, RenderOptions, SimdLanes, load_scene};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The system allocator, counting the allocations made through it (every thread's).
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is passed on unchanged to the system allocator, which upholds
// GlobalAlloc's contract; the counter is a relaxed atomic and allocates nothing.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: the caller's layout, as GlobalAlloc::alloc requires.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above, with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made while `f` runs.
fn allocations(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    f();
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

/// Part 6 held still while the camera circles it, as the window's orbit moves it: once the first
/// laps have sized the buffers and compiled the tiles' pruned trees for the views they pass, a
/// further lap over the same views renders every frame into the same buffers, in the window's byte
/// order, without one allocation (the tile batches come back from the last frame, the pruning
/// walk keeps nothing on the heap).
#[test]
fn a_frame_allocates_nothing_once_warm() {
    for (w, h) in [(320, 180), (1280, 720)] {
        let counts = last_lap_allocations(RenderOptions::new(w, h).with_order(ColorOrder::Bgra));
        assert!(counts.iter().all(|&n| n == 0), "{w}x{h}: allocations a frame on the last lap: {counts:?}");
    }
}

/// The allocations of each frame of the last lap (see above).
fn last_lap_allocations(opts: RenderOptions) -> Vec<usize> {
    let scene = load_scene("part6", 3.44).expect("built-in scene loads");
    let mut prepared = Prepared::<SimdLanes>::new(&scene);
    let centre = scene.camera.target;
    let lap: Vec<_> = (0..12)
        .map(|i| {
            let mut camera = scene.camera;
            let a = i as f64 * std::f64::consts::TAU / 12.0;
            let (offset, up) = (camera.eye - centre, DVec3::Y);
            camera.eye = centre + DQuat::from_axis_angle(up, a) * offset;
            camera
        })
        .collect();
    let mut frame = Frame::default();
    // Three laps, so that every worker has held its tile batch at once before the count (the
    // pool keeps as many as were ever out together).
    for _ in 0..3 {
        for &camera in &lap {
            prepared.scene.camera = camera;
            prepared.render_into(&opts, &mut frame);
        }
    }
    lap.iter()
        .map(|&camera| {
            prepared.scene.camera = camera;
            allocations(|| prepared.render_into(&opts, &mut frame))
        })
        .collect()
}
