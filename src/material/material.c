/* The material (material.h): every material option read and checked here,
   once per network, and the laws that use it (the repulsion and link
   potentials). Units: MPa, µm, pJ, N/m. */
#include "fibrilnet.h"

const char *const FNRepulsionForms[] = {"wca", "cut", "wca_c2", "FNRepulsionForm", "FN_REPULSION_", NULL};
const char *const FNLinkLaws[]       = {"linear", "bilinear", "FNLinkLaw", "FN_LINK_", NULL};

static PetscErrorCode CheckPositive(const char option[], PetscReal value)
{
  PetscFunctionBeginUser;
  PetscCheck(value > 0 && !PetscIsInfOrNanReal(value), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "%s %g: expected a positive number", option, (double)value);
  PetscFunctionReturn(0);
}

static PetscErrorCode FibrilMaterialFromOptions(FNFibrilMaterial *m)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Fibril material", NULL);
  m->fibril_modulus = 1.0e4;
  PetscCall(PetscOptionsReal("-fibril_modulus", "Young's modulus E of a fibril (MPa)", NULL, m->fibril_modulus, &m->fibril_modulus, NULL));
  m->fibril_diameter = 0.075;
  PetscCall(PetscOptionsReal("-fibril_diameter", "Fibril diameter d (um)", NULL, m->fibril_diameter, &m->fibril_diameter, NULL));
  m->segment_length = 0.150;
  PetscCall(PetscOptionsReal("-segment_length", "Segment length a, the node spacing along a fibril (um)", NULL, m->segment_length, &m->segment_length, NULL));
  PetscOptionsEnd();
  PetscCall(CheckPositive("-fibril_modulus", m->fibril_modulus));
  PetscCall(CheckPositive("-fibril_diameter", m->fibril_diameter));
  PetscCall(CheckPositive("-segment_length", m->segment_length));
  PetscFunctionReturn(0);
}

/* The stiffnesses default to those of the fibril material m. */
static PetscErrorCode FibrilStiffnessFromOptions(const FNFibrilMaterial *m, FNFibrilStiffness *s)
{
  const PetscReal d2 = m->fibril_diameter * m->fibril_diameter;

  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Fibril stiffness (defaults from the material)", NULL);
  s->k_stretch = PETSC_PI * m->fibril_modulus * d2 / (4 * m->segment_length);
  PetscCall(PetscOptionsReal("-k_stretch", "Segment stretching stiffness k_f = pi E d^2/(4a) (N/m = uN/um)", NULL, s->k_stretch, &s->k_stretch, NULL));
  s->k_bend = 3 * PETSC_PI * m->fibril_modulus * d2 * d2 / (64 * m->segment_length);
  PetscCall(PetscOptionsReal("-k_bend", "Bending constant K = 3 pi E d^4/(64a) of K(1-cos phi) (pJ)", NULL, s->k_bend, &s->k_bend, NULL));
  PetscOptionsEnd();
  PetscCall(CheckPositive("-k_stretch", s->k_stretch));
  PetscCheck(s->k_bend >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-k_bend %g: expected a number >= 0", (double)s->k_bend);
  PetscFunctionReturn(0);
}

static PetscErrorCode RepulsionFromOptions(FNRepulsionParameters *p)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Repulsion between nodes of different fibrils", NULL);
  p->form = FN_REPULSION_WCA;
  PetscCall(PetscOptionsEnum("-repulsion", "Form: wca (cut at 2^(1/6) sigma, shifted: smooth), cut (the paper's, cut at sigma: force jumps) or wca_c2 (wca with its curvature continuous at the cut-off too)", NULL, FNRepulsionForms, (PetscEnum)p->form,
                             (PetscEnum *)&p->form, NULL));
  p->epsilon = 0.165;
  PetscCall(PetscOptionsReal("-lj_epsilon", "Lennard-Jones epsilon (pJ)", NULL, p->epsilon, &p->epsilon, NULL));
  p->sigma = 0.075;
  PetscCall(PetscOptionsReal("-lj_sigma", "Lennard-Jones sigma (um)", NULL, p->sigma, &p->sigma, NULL));
  PetscOptionsEnd();
  PetscCall(CheckPositive("-lj_epsilon", p->epsilon));
  PetscCall(CheckPositive("-lj_sigma", p->sigma));
  PetscFunctionReturn(0);
}

PetscReal FNRepulsionRange(const FNRepulsionParameters *p)
{
  return p->form == FN_REPULSION_CUT ? p->sigma : PetscPowReal(2.0, 1.0 / 6.0) * p->sigma;
}

void FNRepulsionPotential(const FNRepulsionParameters *p, PetscReal r, PetscReal *phi, PetscReal *dphi, PetscReal *d2phi)
{
  const PetscReal s2 = PetscSqr(p->sigma / r), s6 = s2 * s2 * s2, s12 = s6 * s6;

  *phi   = 4 * p->epsilon * (s12 - s6) + (p->form == FN_REPULSION_CUT ? 0 : p->epsilon);
  *dphi  = 4 * p->epsilon * (-12 * s12 + 6 * s6) / r;
  *d2phi = 4 * p->epsilon * (156 * s12 - 42 * s6) / (r * r);
  if (p->form == FN_REPULSION_WCA_C2) {
    /* WCA's curvature at its cut-off r_c is 72 ε / r_c² (≈ 1676 N/m by
       default): taken off as a parabola about r_c, which keeps the energy
       and the force zero there and leaves the curvature continuous. */
    const PetscReal rc = PetscPowReal(2.0, 1.0 / 6.0) * p->sigma, c = 72 * p->epsilon / (rc * rc);
    *phi -= 0.5 * c * (r - rc) * (r - rc);
    *dphi -= c * (r - rc);
    *d2phi -= c;
  }
}

static PetscErrorCode LinkFromOptions(FNLinkParameters *p)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Cross-link springs", NULL);
  p->law = FN_LINK_LINEAR;
  PetscCall(PetscOptionsEnum("-link_law", "Spring law: linear, or bilinear (stiffening above -link_strain1)", NULL, FNLinkLaws, (PetscEnum)p->law, (PetscEnum *)&p->law, NULL));
  p->k1 = 13.3;
  PetscCall(PetscOptionsReal("-link_k", "Link spring stiffness k_l (the low-strain k_l1 when bilinear) (N/m)", NULL, p->k1, &p->k1, NULL));
  p->k2 = 1330;
  PetscCall(PetscOptionsReal("-link_k2", "Bilinear links: stiffness k_l2 above the strain -link_strain1 (N/m)", NULL, p->k2, &p->k2, NULL));
  p->strain1 = 0.1;
  PetscCall(PetscOptionsReal("-link_strain1", "Bilinear links: spring strain eps1 where the stiffness changes", NULL, p->strain1, &p->strain1, NULL));
  PetscOptionsEnd();
  PetscCall(CheckPositive("-link_k", p->k1));
  PetscCall(CheckPositive("-link_k2", p->k2));
  PetscCall(CheckPositive("-link_strain1", p->strain1));
  PetscFunctionReturn(0);
}

PetscErrorCode FNMaterialFromOptions(FNMaterial *material)
{
  PetscFunctionBeginUser;
  PetscCall(FibrilMaterialFromOptions(&material->fibril));
  PetscCall(FibrilStiffnessFromOptions(&material->fibril, &material->stiffness));
  PetscCall(RepulsionFromOptions(&material->repulsion));
  PetscCall(LinkFromOptions(&material->link));
  PetscFunctionReturn(0);
}

void FNLinkPotential(const FNLinkParameters *p, PetscReal b, PetscReal r, PetscReal *phi, PetscReal *dphi, PetscReal *d2phi)
{
  const PetscReal r1 = b * (1 + p->strain1);

  if (p->law == FN_LINK_LINEAR || r <= r1) {
    *phi   = 0.5 * p->k1 * PetscSqr(r - b);
    *dphi  = p->k1 * (r - b);
    *d2phi = p->k1;
  } else {
    const PetscReal f1 = p->k1 * (r1 - b);
    *phi               = 0.5 * p->k1 * PetscSqr(r1 - b) + f1 * (r - r1) + 0.5 * p->k2 * PetscSqr(r - r1);
    *dphi              = f1 + p->k2 * (r - r1);
    *d2phi             = p->k2;
  }
}
