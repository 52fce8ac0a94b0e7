scrim_part(model SOURCES cost_model.cpp DEPS scrim_schedule)
