# Offline runs over recorded files: io/ (recordings, BROAD, CSV output) combined with fusion/, arm/,
# noise/ and calib/. A module of its own because io/ must not depend on those (nor they on io/);
# the `armtrack` subcommands only parse options and print what these functions report.
armtrack_module(offline armtrack::arm armtrack::fusion armtrack::noise armtrack::calib armtrack::io
  armtrack::core)
