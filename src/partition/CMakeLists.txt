scrim_part(partition SOURCES kd_tree.cpp box_order.cpp DEPS scrim_scene scrim_volume)
