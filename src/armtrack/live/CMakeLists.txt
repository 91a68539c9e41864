armtrack_module(live armtrack::arm armtrack::io armtrack::protocol armtrack::core Boost::boost OpenSSL::SSL OpenSSL::Crypto PkgConfig::MOSQUITTO PkgConfig::LIBLO Threads::Threads nlohmann_json::nlohmann_json)
# Where the viewer's files are found when no --web flag or ARMTRACK_WEB says otherwise: the
# source tree's web/ and node_modules/ (a build runs from its clone).
target_compile_definitions(armtrack_live PRIVATE ARMTRACK_WEB_DIR="${PROJECT_SOURCE_DIR}/web"
  ARMTRACK_NODE_MODULES_DIR="${PROJECT_SOURCE_DIR}/node_modules")
