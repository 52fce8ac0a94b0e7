scrim_part(base SOURCES aligned_buffer.cpp files.cpp memory.cpp strings.cpp trace.cpp)
