# Clinic sync (docs/clinic.md): the clinic server's upload API (an ApiRoute of live::Server) and
# the home system's resumable HTTPS uploader, with their queue state in the session store.
# Above live/ and store/, below app/.
armtrack_module(sync armtrack::live armtrack::store armtrack::io armtrack::core Boost::boost
  OpenSSL::SSL OpenSSL::Crypto Threads::Threads nlohmann_json::nlohmann_json)
