# Offline re-scoring of a recording: IMU CSV (io/) → arm tracker (arm/) → exercise engine
# (train/) → trials CSV. Above arm and train, below app (`armtrack train`).
armtrack_module(offline armtrack::train armtrack::arm armtrack::io armtrack::core
  nlohmann_json::nlohmann_json)
