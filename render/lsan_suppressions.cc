// LeakSanitizer hook (only consulted in -DIMAPSIM_SANITIZE=ON builds, harmless otherwise).
// Mesa's OSMesa keeps a few hundred bytes per context (its framebuffer records, allocated in
// OSMesaMakeCurrent) until process exit; OsmesaRenderer destroys its context, so what is left
// is Mesa's own, bounded per context and not per frame.
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }
