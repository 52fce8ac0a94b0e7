scrim_part(base SOURCES files.cpp memory.cpp strings.cpp)
