scrim_part(model SOURCES cost_model.cpp compositor_choice.cpp DEPS scrim_schedule)
