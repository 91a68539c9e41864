# Offline scenario runs: sim/ (the emulated board) writing its files through io/ (and arm.json
# through arm/). A module of its own because sim/ must not depend on io/ or arm/ (nor they on sim/).
# The simulated training patient (training_patient.hpp) also runs the exercise engine (train/) on
# the true poses; offline/ writes its trials CSV.
armtrack_module(simulate armtrack::offline armtrack::train armtrack::arm armtrack::sim
  armtrack::io armtrack::firmware armtrack::protocol armtrack::core nlohmann_json::nlohmann_json)
