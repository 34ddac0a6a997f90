/* Fibril bending: K (1 − cos φ) at each interior node m of a chain p–m–q,
   φ the deflection angle between u = x_m − x_p and v = x_q − x_m
   (LAMMPS's angle_style cosine). */
#include "fibrilnet.h"

typedef struct {
  PetscReal k;
} Bend;

/* Node coefficients of u and v: u = x_m − x_p, v = x_q − x_m. */
static const PetscReal coefficient[3][2] = {{-1, 0}, {1, -1}, {0, 1}};

typedef struct {
  PetscReal u[3], v[3], a, b, c; /* vectors, their lengths, cos φ */
  PetscReal one_minus_c;         /* 1 − cos φ = |û − v̂|²/2, without the cancellation of 1 − c */
  PetscReal gu[3], gv[3];        /* ∂c/∂u, ∂c/∂v */
} Angle;

static PetscErrorCode ComputeAngle(const PetscReal *x, const PetscInt *node, Angle *t)
{
  PetscReal half_gap2 = 0;

  PetscFunctionBeginUser;
  PetscCall(FNSeparation(x, node[0], node[1], t->u, &t->a));
  PetscCall(FNSeparation(x, node[1], node[2], t->v, &t->b));
  for (PetscInt k = 0; k < 3; k++) half_gap2 += 0.5 * PetscSqr(t->u[k] / t->a - t->v[k] / t->b);
  t->one_minus_c = half_gap2;
  t->c           = 1 - half_gap2;
  for (PetscInt k = 0; k < 3; k++) {
    t->gu[k] = (t->v[k] / t->b - t->c * t->u[k] / t->a) / t->a;
    t->gv[k] = (t->u[k] / t->a - t->c * t->v[k] / t->b) / t->b;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode Energy(FNTerm term, const PetscReal *x, PetscReal *energy, PetscReal *gradient)
{
  const PetscReal K   = ((Bend *)term->data)->k;
  PetscReal       sum = 0;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < FNTermCount(term); k++) {
    const PetscInt  e    = FNTermElement(term, k);
    const PetscInt *node = &term->element[3 * e];
    Angle           t;

    if (FNTermElementBroken(term, e)) continue;
    PetscCall(ComputeAngle(x, node, &t));
    sum += K * t.one_minus_c;
    if (!gradient) continue;
    for (PetscInt n = 0; n < 3; n++)
      for (PetscInt k = 0; k < 3; k++) gradient[3 * node[n] + k] -= K * (coefficient[n][0] * t.gu[k] + coefficient[n][1] * t.gv[k]);
  }
  *energy += sum;
  PetscFunctionReturn(0);
}

/* local = factor Cᵀ q C: a matrix q on (u, v) as the 9x9 one on the
   element's three nodes. */
static void ToNodes(PetscReal factor, const PetscReal q[2][2][3][3], PetscReal local[81])
{
  for (PetscInt A = 0; A < 3; A++)
    for (PetscInt B = 0; B < 3; B++)
      for (PetscInt i = 0; i < 3; i++)
        for (PetscInt j = 0; j < 3; j++) {
          PetscReal sum = 0;
          for (PetscInt s = 0; s < 2; s++)
            for (PetscInt r = 0; r < 2; r++) sum += coefficient[A][s] * coefficient[B][r] * q[s][r][i][j];
          local[(3 * A + i) * 9 + 3 * B + j] = factor * sum;
        }
}

/* The element's convex part (its Hessian projected onto the positive
   semidefinite cone) from a 6x6 eigenproblem in place of the 9x9 one, which
   took most of the convex part's assembly. The element Hessian is
   Cᵀ H₆ C, with H₆ = −K ∂²c/∂(u, v)² and C the map from the nodes to (u, v),
   whose C Cᵀ = [[2, −1], [−1, 2]] ⊗ I₃ is the same for every element. With
   S = (C Cᵀ)^½, C = S W and W has orthonormal rows, so the projection of
   Cᵀ H₆ C is Wᵀ [S H₆ S]₊ W = Cᵀ S⁻¹ [S H₆ S]₊ S⁻¹ C. local holds the
   exact element Hessian and is replaced only when S H₆ S is indefinite. */
static PetscErrorCode ConvexPart(PetscReal K, const PetscReal h[2][2][3][3], PetscReal local[81])
{
  const PetscReal root3 = PetscSqrtReal(3.0);
  /* S and S⁻¹ on (u, v): eigenvalues 1 on (1, 1) and √3 (S) or 1/√3 (S⁻¹) on (1, −1) */
  const PetscReal S[2][2]     = {{0.5 * (1 + root3), 0.5 * (1 - root3)}, {0.5 * (1 - root3), 0.5 * (1 + root3)}};
  const PetscReal S_inv[2][2] = {{0.5 * (1 + 1 / root3), 0.5 * (1 - 1 / root3)}, {0.5 * (1 - 1 / root3), 0.5 * (1 + 1 / root3)}};
  PetscReal       M[36], Q[2][2][3][3];
  PetscBool       projected;

  PetscFunctionBeginUser;
  for (PetscInt s = 0; s < 2; s++)
    for (PetscInt r = 0; r < 2; r++)
      for (PetscInt i = 0; i < 3; i++)
        for (PetscInt j = 0; j < 3; j++) {
          PetscReal sum = 0;
          for (PetscInt p = 0; p < 2; p++)
            for (PetscInt q = 0; q < 2; q++) sum += S[s][p] * h[p][q][i][j] * S[q][r];
          M[(3 * s + i) * 6 + 3 * r + j] = -K * sum;
        }
  PetscCall(FNProjectPositiveSemidefinite(6, M, &projected));
  if (!projected) PetscFunctionReturn(0);
  for (PetscInt s = 0; s < 2; s++)
    for (PetscInt r = 0; r < 2; r++)
      for (PetscInt i = 0; i < 3; i++)
        for (PetscInt j = 0; j < 3; j++) {
          PetscReal sum = 0;
          for (PetscInt p = 0; p < 2; p++)
            for (PetscInt q = 0; q < 2; q++) sum += S_inv[s][p] * M[(3 * p + i) * 6 + 3 * q + j] * S_inv[q][r];
          Q[s][r][i][j] = sum;
        }
  ToNodes(1, Q, local);
  PetscFunctionReturn(0);
}

static PetscErrorCode Hessian(FNTerm term, const PetscReal *x, const FNHessianTarget *target)
{
  const PetscReal K = ((Bend *)term->data)->k;
  PetscReal       local[81];

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < FNTermCount(term); k++) {
    const PetscInt e = FNTermElement(term, k);
    Angle          t;
    PetscReal      h[2][2][3][3]; /* ∂²c/∂s∂t for s, t in {u, v} */

    if (FNTermElementBroken(term, e)) continue;
    PetscCall(ComputeAngle(x, &term->element[3 * e], &t));
    for (PetscInt i = 0; i < 3; i++) {
      const PetscReal ui = t.u[i] / t.a, vi = t.v[i] / t.b;
      for (PetscInt j = 0; j < 3; j++) {
        const PetscReal uj = t.u[j] / t.a, vj = t.v[j] / t.b, delta = i == j ? 1.0 : 0.0;
        h[0][0][i][j] = -(ui * t.gu[j] + t.gu[i] * uj) / t.a - t.c * (delta - ui * uj) / (t.a * t.a);
        h[1][1][i][j] = -(vi * t.gv[j] + t.gv[i] * vj) / t.b - t.c * (delta - vi * vj) / (t.b * t.b);
        h[0][1][i][j] = ((delta - vi * vj) / t.b - ui * t.gv[j]) / t.a;
      }
    }
    for (PetscInt i = 0; i < 3; i++)
      for (PetscInt j = 0; j < 3; j++) h[1][0][i][j] = h[0][1][j][i];
    ToNodes(-K, h, local);
    if (target->convex) PetscCall(ConvexPart(K, h, local));
    FNHessianAddElement(target, e, local);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode ElementState(FNTerm term, const PetscReal *x, PetscReal *energy, PetscReal *strain)
{
  const PetscReal K = ((Bend *)term->data)->k;

  PetscFunctionBeginUser;
  for (PetscInt e = 0; e < term->n_elements; e++) {
    Angle t;

    if (FNTermElementBroken(term, e)) {
      if (energy) energy[e] = 0;
      if (strain) strain[e] = 0;
      continue;
    }
    PetscCall(ComputeAngle(x, &term->element[3 * e], &t));
    if (energy) energy[e] = K * t.one_minus_c;
    if (strain) strain[e] = PetscAcosReal(PetscMin(PetscMax(t.c, -1.0), 1.0));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode Setup(FNTerm term)
{
  const FNFibrilStiffness stiffness = term->net->material.stiffness;
  Bend                   *bend;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&bend));
  bend->k            = stiffness.k_bend;
  term->data         = bend;
  term->npe          = 3;
  term->n_elements   = term->net->n_bends;
  term->element      = term->net->bend;
  term->broken       = term->net->bend_broken;
  term->broken_group = 1;
  PetscFunctionReturn(0);
}

static PetscErrorCode View(FNTerm term, PetscViewer viewer)
{
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(viewer, "bend: %" PetscInt_FMT " interior nodes, K %g pJ\n", term->n_elements, (double)((Bend *)term->data)->k));
  PetscFunctionReturn(0);
}

PetscErrorCode FNTermCreate_Bend(FNTerm term)
{
  PetscFunctionBeginUser;
  term->ops = (FNTermOps){.setup = Setup, .energy = Energy, .hessian = Hessian, .element_state = ElementState, .view = View};
  PetscFunctionReturn(0);
}
