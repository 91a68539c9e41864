# Offline runs over recorded files: io/ (recordings, BROAD, CSV and HTML output) combined with
# fusion/, arm/, train/, noise/ and calib/ — re-scoring a recording (IMU CSV → arm tracker →
# exercise engine → trials CSV, `armtrack train`), orientation and arm pose of a recording, the
# BROAD scores, Allan analysis, calibration procedures and the sensor report. A module of its own
# because io/ must not depend on those (nor they on io/); above them, below app.
armtrack_module(offline armtrack::live armtrack::store armtrack::train armtrack::arm armtrack::fusion armtrack::noise
  armtrack::calib armtrack::io armtrack::core nlohmann_json::nlohmann_json)
