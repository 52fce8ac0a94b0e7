scrim_part(render SOURCES classification.cpp macro_cells.cpp ray_caster.cpp depth_of_field.cpp
           DEPS scrim_scene scrim_volume scrim_image OpenMP::OpenMP_CXX)
