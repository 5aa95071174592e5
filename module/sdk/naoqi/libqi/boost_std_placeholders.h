// Force-included (-include) when libqi is built and wherever its headers are: libqi 4.0.5
// hands std::placeholders (_1, _2, ...) to boost::bind, which Boost accepts only from 1.75,
// where boost/bind/std_placeholders.hpp specialises boost::is_placeholder for them. Debian 12's
// Boost is 1.74 (and must stay the one Boost in the process: OMPL and HoloNav's Asio/Beast use
// it), so this gives 1.74 the same specialisations. With Boost >= 1.75 it does nothing.
// A change to this file changes libqi's cache key (module/sdk/naoqi/libqi/libqi.cmake).
#pragma once

#include <boost/version.hpp>

#if BOOST_VERSION < 107500
#include <boost/is_placeholder.hpp>
#include <functional>
#include <type_traits>

namespace boost {
#define HOLONAV_STD_PLACEHOLDER(N)                                             \
  template <>                                                                  \
  struct is_placeholder<std::decay<decltype(std::placeholders::_##N)>::type> { \
    enum _vt { value = N };                                                    \
  };
HOLONAV_STD_PLACEHOLDER(1)
HOLONAV_STD_PLACEHOLDER(2)
HOLONAV_STD_PLACEHOLDER(3)
HOLONAV_STD_PLACEHOLDER(4)
HOLONAV_STD_PLACEHOLDER(5)
HOLONAV_STD_PLACEHOLDER(6)
HOLONAV_STD_PLACEHOLDER(7)
HOLONAV_STD_PLACEHOLDER(8)
HOLONAV_STD_PLACEHOLDER(9)
#undef HOLONAV_STD_PLACEHOLDER
}  // namespace boost
#endif
