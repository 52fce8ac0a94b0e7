scrim_part(partition SOURCES kd_tree.cpp DEPS scrim_scene scrim_volume)
