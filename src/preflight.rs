//! Checks that must run before any shared library initialises.
//!
//! Contract: when the process starts in a working folder that no longer exists (deleted or
//! moved away), hrigym prints one line naming the problem and exits with status 1 before any
//! library runs. Why before `main`: libtorch's bundled oneMKL resolves its own path while the
//! shared libraries initialise and aborts with "Cannot load libtorch_cpu.so" when the working
//! folder is gone; the executable's `.preinit_array` runs before every shared object's
//! initialisers (the ELF gABI), so this is the one place a clear message can come first.

/// The check; see the module docs. Only libc: Rust's runtime is not set up yet.
extern "C" fn working_folder_exists() {
    let mut buf = [0u8; 4096];
    // SAFETY: getcwd writes at most `buf.len()` bytes into `buf`; errno is read right after.
    let failed = unsafe { libc::getcwd(buf.as_mut_ptr().cast(), buf.len()).is_null() };
    // ERANGE (a path longer than the buffer) means the folder exists: only ENOENT stops us.
    // SAFETY: errno's location is valid on the calling thread.
    if failed && unsafe { *libc::__errno_location() } == libc::ENOENT {
        let msg = b"error: the working folder no longer exists (deleted or moved): cd into an existing folder and run hrigym again\n";
        // SAFETY: writes a static buffer to stderr and ends the process without running any
        // destructor (none is set up yet).
        unsafe {
            libc::write(2, msg.as_ptr().cast(), msg.len());
            libc::_exit(1);
        }
    }
}

/// Registers [`working_folder_exists`] in the executable's `.preinit_array`.
#[used]
#[unsafe(link_section = ".preinit_array")]
static PREINIT: extern "C" fn() = working_folder_exists;
