armtrack_module(io armtrack::protocol armtrack::core Boost::boost Threads::Threads hdf5::hdf5 nlohmann_json::nlohmann_json)
