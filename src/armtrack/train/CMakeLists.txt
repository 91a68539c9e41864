armtrack_module(train armtrack::arm armtrack::core nlohmann_json::nlohmann_json)
