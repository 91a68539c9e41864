armtrack_module(arm armtrack::fusion armtrack::calib armtrack::core nlohmann_json::nlohmann_json)
