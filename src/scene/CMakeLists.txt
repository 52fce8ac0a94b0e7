scrim_part(scene SOURCES camera.cpp color_space.cpp transfer_function.cpp presets.cpp scene.cpp
           DEPS scrim_base nlohmann_json::nlohmann_json)
