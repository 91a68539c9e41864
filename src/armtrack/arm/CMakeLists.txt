armtrack_module(arm armtrack::calib armtrack::core nlohmann_json::nlohmann_json)
