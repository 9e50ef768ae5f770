//! Presenting through the X server's shared memory (MIT-SHM): the frame's words are copied into
//! a segment the server has attached, and the server copies them onto the window from there.
//!
//! Why: minifb presents with `XPutImage`, which writes the whole image down the X connection
//! (8 MB a 1080p frame: about 1.6 ms of the window thread's CPU) for the server to read back
//! and copy (Xvfb: 2–3.5 ms of its own a frame), on the same cores the render needs. Through a
//! shared segment the request carries no pixels. Where the server has no MIT-SHM (a remote
//! display), or the segment cannot be made or attached, [`ShmImage::new`] says so and the window
//! presents through minifb as before.
//!
//! This is the crate's one use of `unsafe`: Xlib and System V shared memory are C interfaces.

use minifb::Window;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle, RawDisplayHandle, RawWindowHandle};
use std::os::raw::c_int;
use std::sync::atomic::{AtomicBool, Ordering};
use x11_dl::xlib::{self, Xlib};
use x11_dl::xshm::{XShmSegmentInfo, Xext};

/// Set by [`note_x_error`] while a segment is being attached.
static ATTACH_FAILED: AtomicBool = AtomicBool::new(false);

/// An Xlib error handler that records the error instead of exiting (Xlib's default): a server
/// that cannot attach the segment (another host's, or one without access to it) answers with an
/// error, and the window then presents through minifb.
extern "C" fn note_x_error(_: *mut xlib::Display, _: *mut xlib::XErrorEvent) -> c_int {
    ATTACH_FAILED.store(true, Ordering::SeqCst);
    0
}

/// An image in a shared segment attached by the X server, the size of the window it is shown in.
///
/// It uses the X connection of the minifb window it was made for: it must be dropped before
/// that window (the window loop declares it after the window, so it is dropped first).
pub(super) struct ShmImage {
    xlib: Xlib,
    xext: Xext,
    display: *mut xlib::Display,
    window: xlib::Window,
    gc: xlib::GC,
    image: *mut xlib::XImage,
    /// Boxed: Xlib keeps its address in `image`.
    segment: Box<XShmSegmentInfo>,
    size: (usize, usize),
    /// Whether a put may still be reading the segment.
    in_flight: bool,
}

impl ShmImage {
    /// A shared image of `width` × `height` for `window`, or why there is none.
    pub(super) fn new(window: &Window, width: usize, height: usize) -> Result<ShmImage, String> {
        let display = match window.display_handle().map_err(|e| e.to_string())?.as_raw() {
            RawDisplayHandle::Xlib(h) => h.display.ok_or("no Xlib display")?.as_ptr().cast::<xlib::Display>(),
            _ => return Err("not an Xlib window".into()),
        };
        let window = match window.window_handle().map_err(|e| e.to_string())?.as_raw() {
            RawWindowHandle::Xlib(h) => h.window,
            _ => return Err("not an Xlib window".into()),
        };
        let (w, h) =
            (u32::try_from(width).map_err(|e| e.to_string())?, u32::try_from(height).map_err(|e| e.to_string())?);
        let xlib = Xlib::open().map_err(|e| e.to_string())?;
        let xext = Xext::open().map_err(|e| e.to_string())?;
        // SAFETY: `display` is the open connection of the live minifb window (its handle was just
        // read from it), used on the thread that owns the window. Every pointer passed below is
        // either that display, an object created on it here, or `segment`, which outlives the
        // image that points at it. Each failure path frees what was made before it.
        unsafe {
            if (xext.XShmQueryExtension)(display) == 0 {
                return Err("the X server has no MIT-SHM".into());
            }
            let screen = (xlib.XDefaultScreen)(display);
            let (visual, depth) = ((xlib.XDefaultVisual)(display, screen), (xlib.XDefaultDepth)(display, screen));
            // The frame's words are 0RGB: the screen must take 8 bits a channel in those places
            // (a 30-bit screen would not; minifb's own present is left to such screens).
            let masks = ((*visual).red_mask, (*visual).green_mask, (*visual).blue_mask);
            if masks != (0xff_0000, 0xff00, 0xff) {
                return Err(format!("a visual with channel masks {masks:x?}"));
            }
            let mut segment = Box::new(XShmSegmentInfo {
                shmseg: 0,
                shmid: -1,
                shmaddr: std::ptr::null_mut(),
                readOnly: xlib::False,
            });
            let image = (xext.XShmCreateImage)(
                display,
                visual,
                depth as u32,
                xlib::ZPixmap,
                std::ptr::null_mut(),
                &mut *segment,
                w,
                h,
            );
            if image.is_null() {
                return Err("XShmCreateImage failed".into());
            }
            // The frame's words are 0RGB, 32 bits a pixel, rows packed: the image must be too.
            let (bits, row) = ((*image).bits_per_pixel, (*image).bytes_per_line);
            if bits != 32 || row as usize != 4 * width {
                (xlib.XDestroyImage)(image);
                return Err(format!("a {bits}-bit image of {row} bytes a row"));
            }
            let bytes = 4 * width * height;
            let id = libc::shmget(libc::IPC_PRIVATE, bytes, libc::IPC_CREAT | 0o600);
            if id < 0 {
                (xlib.XDestroyImage)(image);
                return Err(format!("shmget of {bytes} bytes failed"));
            }
            let addr = libc::shmat(id, std::ptr::null(), 0);
            // Marked for removal once the server has it too (Linux would let the server attach a
            // removed segment, other systems not): it then lives while attached, and the kernel
            // frees it when both sides detach, even should the process die.
            let remove = || libc::shmctl(id, libc::IPC_RMID, std::ptr::null_mut());
            if addr as isize == -1 {
                remove();
                (xlib.XDestroyImage)(image);
                return Err("shmat failed".into());
            }
            segment.shmid = id;
            segment.shmaddr = addr.cast();
            (*image).data = addr.cast();
            ATTACH_FAILED.store(false, Ordering::SeqCst);
            let previous = (xlib.XSetErrorHandler)(Some(note_x_error));
            (xext.XShmAttach)(display, &mut *segment);
            (xlib.XSync)(display, xlib::False);
            (xlib.XSetErrorHandler)(previous);
            remove();
            if ATTACH_FAILED.load(Ordering::SeqCst) {
                (*image).data = std::ptr::null_mut();
                (xlib.XDestroyImage)(image);
                libc::shmdt(addr);
                return Err("the X server could not attach the segment".into());
            }
            let gc = (xlib.XCreateGC)(display, window, 0, std::ptr::null_mut());
            Ok(ShmImage { xlib, xext, display, window, gc, image, segment, size: (width, height), in_flight: false })
        }
    }

    /// Its width and height.
    pub(super) fn size(&self) -> (usize, usize) {
        self.size
    }

    /// Shows `words` (0RGB, row by row, at the image's size) in the window.
    pub(super) fn present(&mut self, words: &[u32]) {
        let (w, h) = self.size;
        if words.len() != w * h {
            return;
        }
        // SAFETY: as in `new`: the display and the objects made on it are alive (the window
        // outlives this image); the segment holds `w * h` words (its rows are packed, checked in
        // `new`), and the server is done reading it once `XSync` has returned.
        unsafe {
            if self.in_flight {
                (self.xlib.XSync)(self.display, xlib::False);
            }
            let pixels = std::slice::from_raw_parts_mut(self.segment.shmaddr.cast::<u32>(), w * h);
            pixels.copy_from_slice(words);
            (self.xext.XShmPutImage)(
                self.display,
                self.window,
                self.gc,
                self.image,
                0,
                0,
                0,
                0,
                w as u32,
                h as u32,
                xlib::False,
            );
            (self.xlib.XFlush)(self.display);
        }
        self.in_flight = true;
    }
}

impl Drop for ShmImage {
    fn drop(&mut self) {
        // SAFETY: as in `new`; the server detaches before the segment is unmapped here, and the
        // image's data is unset first so that Xlib does not free the shared memory itself.
        unsafe {
            (self.xlib.XSync)(self.display, xlib::False);
            (self.xext.XShmDetach)(self.display, &mut *self.segment);
            (self.xlib.XSync)(self.display, xlib::False);
            (*self.image).data = std::ptr::null_mut();
            (self.xlib.XDestroyImage)(self.image);
            (self.xlib.XFreeGC)(self.display, self.gc);
            libc::shmdt(self.segment.shmaddr.cast());
        }
    }
}
