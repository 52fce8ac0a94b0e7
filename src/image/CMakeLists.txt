scrim_part(image SOURCES image.cpp blend.cpp fill.cpp packed_rows.cpp sparse_image.cpp png_writer.cpp npy.cpp image_io.cpp
           DEPS scrim_base OpenMP::OpenMP_CXX PNG::PNG)
