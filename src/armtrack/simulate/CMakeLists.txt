# Offline scenario runs: sim/ (the emulated board) writing its files through io/ (and arm.json
# through arm/). A module of its own because sim/ must not depend on io/ or arm/ (nor they on sim/).
armtrack_module(simulate armtrack::sim armtrack::io armtrack::arm armtrack::firmware
  armtrack::protocol armtrack::core nlohmann_json::nlohmann_json)
