scrim_part(composite SOURCES context.cpp exchange.cpp serial_direct_send.cpp direct_send.cpp binary_tree.cpp
           binary_swap.cpp radix_k.cpp registry.cpp
           DEPS scrim_comm scrim_image)
