#pragma once
// The support base of Global Motion Control ("Global Motion Control and Support Base Planning", §III-D): the
// convex hull of the feet's ground contact points in the ground plane, its area, its innermost point r* (the
// area centroid) and its area matrix (eq. 14) with the eigen-axes V_SB is written on. It is the balance
// indicators' support polygon: one ConvexPolygon (poise_kinematics), named here in the paper's terms.
#include "poise/kinematics/convex_polygon.hpp"

namespace poise::gmc {

using SupportBase = ConvexPolygon;
using SupportBaseStatus = ConvexPolygonStatus;

}  // namespace poise::gmc
