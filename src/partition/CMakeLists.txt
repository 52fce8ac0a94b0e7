scrim_part(partition SOURCES kd_tree.cpp DEPS scrim_scene scrim_volume)
# The visibility order of any non-overlapping blocks (issue 37).
target_sources(scrim_partition PRIVATE box_order.cpp)
