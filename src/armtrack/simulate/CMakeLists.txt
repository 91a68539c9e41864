# Offline scenario runs: sim/ (the emulated board) writing its files through io/. A module of
# its own because sim/ must not depend on io/ (nor io/ on sim/).
armtrack_module(simulate armtrack::sim armtrack::io armtrack::firmware armtrack::protocol
  armtrack::core nlohmann_json::nlohmann_json)
