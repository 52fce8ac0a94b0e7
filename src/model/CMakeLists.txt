scrim_part(model SOURCES cost_model.cpp compositor_choice.cpp auto_policy.cpp DEPS scrim_schedule)
