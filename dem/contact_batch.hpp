// Ball-ball contacts in batches: the contact law of contact_law.hpp, with the contact geometry and the
// torques of the contact-forces stage, over a structure of arrays that the compiler vectorises (one
// contact per SIMD lane).
//
// It is the same arithmetic as contact_force(), operation for operation (same expression trees, no fused
// multiply-add, correctly rounded sqrt and division in every lane), so a contact's result is bitwise the
// one of the scalar kernel, whichever lane or batch it lands in and whichever instruction set the
// function was dispatched to (tests/dem/contact_batch_test.cpp checks this on random contacts).
#pragma once

#include <cstddef>

#include "dem/contact_params.hpp"
#include "dem/types.hpp"

namespace dem {

inline constexpr int kContactBatch = 64;

// The inputs of one batch of touching ball-ball pairs (d = x_i - x_j with j's periodic image already
// applied, its squared length, and the two bodies' state), the contact history in and out, and the
// results. Filled lane by lane by the caller, evaluated by pair_contact_batch().
struct alignas(64) PairBatch {
  static constexpr int B = kContactBatch;
  int count = 0;
  // inputs. Every array starts on a 64-byte boundary (each is 512 bytes long): unaligned, the vectoriser
  // peeled up to 7 lanes of every batch to reach the alignment and ran them scalar, half the kernel's time
  alignas(64) double dx[B];
  double dy[B], dz[B], dist2[B];
  double ri[B], rj[B], mi[B], mj[B];
  double vix[B], viy[B], viz[B], wix[B], wiy[B], wiz[B];
  double vjx[B], vjy[B], vjz[B], wjx[B], wjy[B], wjz[B];
  // history: in, and out after the call
  double fsx[B], fsy[B], fsz[B], mrx[B], mry[B], mrz[B];
  // results: force on i, torque on i, torque on j (in i's frame)
  double fx[B], fy[B], fz[B], tix[B], tiy[B], tiz[B], tjx[B], tjy[B], tjz[B];
};

static_assert(offsetof(PairBatch, dx) % 64 == 0 && sizeof(PairBatch::dx) % 64 == 0,
              "every lane array of a PairBatch starts on a 64-byte boundary");

// Evaluates lanes [0, b.count) of b. Requires dist2 < (ri + rj)² > 0 in every lane (touching pairs).
void pair_contact_batch(const LinearParams& p, const ContactModel& model, double dt, PairBatch& b);

// The inputs of one batch of touching ball-wall contacts (the ContactGeom of contact_law.hpp per lane:
// n from the wall to the ball, overlap, relative velocity of the contact points and spin, R̄ = R_ball,
// m_c = m_ball), the history in and out, and contact_force()'s results: the total force, its shear part
// and the rolling moment on the ball. Filled lane by lane by the walls stage.
struct alignas(64) WallBatch {
  static constexpr int B = kContactBatch;
  // inputs (every array on a 64-byte boundary, as in PairBatch)
  alignas(64) double nx[B];
  double ny[B], nz[B], delta[B];
  double vrx[B], vry[B], vrz[B], wrx[B], wry[B], wrz[B], r_eff[B], m_eff[B];
  // history: in, and out after the call
  double fsx[B], fsy[B], fsz[B], mrx[B], mry[B], mrz[B];
  // results
  double fx[B], fy[B], fz[B], shx[B], shy[B], shz[B], mx[B], my[B], mz[B];
  int count = 0;
};

static_assert(offsetof(WallBatch, nx) % 64 == 0 && sizeof(WallBatch::nx) % 64 == 0,
              "every lane array of a WallBatch starts on a 64-byte boundary");

// Evaluates lanes [0, b.count) of b with contact_force()'s bits. Requires delta > 0 in every lane.
void wall_contact_batch(const LinearParams& p, const ContactModel& model, double dt, WallBatch& b);

}  // namespace dem
