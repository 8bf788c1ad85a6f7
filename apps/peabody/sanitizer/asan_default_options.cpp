// Built into the peabody executable only when it is built with
// AddressSanitizer (PEABODY_SANITIZE): the runtime's built-in options, which
// ASAN_OPTIONS still overrides flag by flag.
//
// intercept_tls_get_addr=0: the executable dlopens peabody-imaging.so, so the
// thread-local storage of the module and of the libraries it brings (TBB,
// OpenImageIO, ...) is dynamic and reached through __tls_get_addr. GCC 12's
// sanitizer runtime intercepts that call to learn each block's range, and
// takes any block that starts 16 bytes past a page boundary for one of glibc
// 2.19 to 2.24, which put a header in front: it reads the two words before the
// block as its start and size. Since glibc 2.25 there is no such header, and a block
// malloc'd at that offset by chance gives a range like {0x3ae0, 0x1000001102};
// LeakSanitizer's tracer then scans it at exit and dies on SIGSEGV ("Tracer
// caught signal 11"), after the command itself has finished correctly.
// `ASAN_OPTIONS=verbosity=2 build-asan/peabody golden check --dir
// golden/shadow` shows the message "glibc >=2.19 suspected; tls={0x3ae0 ...}".
// Turning the interception off drops only the dynamic blocks from the leak
// scan's roots: that could add a false leak report, never hide a real one.
extern "C" const char* __asan_default_options() { return "intercept_tls_get_addr=0"; }

// LeakSanitizer's built-in suppressions. When decoding a damaged PNG fails
// ("libpng error: IDAT: Read error: hit end of file"), OpenImageIO 2.4
// leaves one error string unfreed: 31 bytes allocated in
// ImageInput::geterror, reported with intercept_tls_get_addr on or off, so
// not an effect of the option above. `peabody render --resume` decodes every
// kept frame to check it, so a truncated PNG frame hits it
// (Sequence.ResumeRendersAgainFramesDamagedAfterTheyWereWritten). Only
// allocations made inside that OpenImageIO function are suppressed.
extern "C" const char* __lsan_default_suppressions() { return "leak:OpenImageIO_v2_4::ImageInput::geterror\n"; }
