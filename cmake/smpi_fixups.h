// Force-included after SMPI's smpi_helpers.h in the smpi preset (smpicxx force-includes that).
// Its function-like macros exit, malloc, calloc, realloc and free collide with C++ names (CLI11's
// App::exit, std::free): scrim undoes them. Nothing is lost: scrim never exits from inside a
// rank, and it asks for SMPI's shared memory explicitly (sim::allocate_shared). The time macros
// (sleep, nanosleep, gettimeofday, clock_gettime) stay, so that a sleeping rank sleeps in
// simulated time.
#undef exit
#undef malloc
#undef calloc
#undef realloc
#undef free
