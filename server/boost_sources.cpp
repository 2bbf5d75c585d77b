// The compiled parts of Asio and Beast, built once for pdr_server (BOOST_ASIO_SEPARATE_COMPILATION
// and BOOST_BEAST_SEPARATE_COMPILATION are set on the target): every other file only
// declares them, which keeps the connection files quick to rebuild.
#include <utility>  // before Asio: Boost 1.74 uses std::exchange without it

#include <boost/asio/impl/src.hpp>
#include <boost/asio/ssl/impl/src.hpp>
#include <boost/beast/src.hpp>
