scrim_part(base SOURCES aligned_buffer.cpp fault.cpp files.cpp memory.cpp simulation.cpp strings.cpp trace.cpp)
