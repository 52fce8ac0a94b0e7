scrim_part(volume SOURCES scalar_type.cpp volume.cpp gzip_stream.cpp data_layout.cpp
           raw_source.cpp nrrd_source.cpp synthetic.cpp open_volume.cpp
           DEPS scrim_base ZLIB::ZLIB OpenMP::OpenMP_CXX)
