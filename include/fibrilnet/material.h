/* The material of a sample: the fibrils' elastic constants and geometry,
   the repulsion between fibrils and the cross-links' spring law, read from
   options once (FNMaterialFromOptions) when a network is built and kept in
   it (FNNetwork_s.material), where the generator, the energy terms, the
   network report and the LAMMPS export read it. Units: MPa, µm, pJ, N/m. */
#pragma once
#include <petsc.h>

typedef struct {
  PetscReal fibril_modulus;  /* E, MPa */
  PetscReal fibril_diameter; /* d, µm */
  PetscReal segment_length;  /* a, µm */
} FNFibrilMaterial;

/* k_f = π E d²/(4a) (N/m) and K = 3π E d⁴/(64a) (pJ), unless given directly. */
typedef struct {
  PetscReal k_stretch, k_bend;
} FNFibrilStiffness;

/* Link springs: linear (k1), or bilinear: k1 up to strain ε₁, k2 above, force continuous. */
typedef enum { FN_LINK_LINEAR, FN_LINK_BILINEAR } FNLinkLaw;
extern const char *const FNLinkLaws[];
typedef struct {
  FNLinkLaw law;
  PetscReal k1, k2, strain1;
} FNLinkParameters;
/* φ(r), φ'(r), φ''(r) of one link spring of rest length b. */
void FNLinkPotential(const FNLinkParameters *p, PetscReal b, PetscReal r, PetscReal *phi, PetscReal *dphi, PetscReal *d2phi);

/* wca: cut at 2^(1/6)σ and shifted (energy and force continuous); cut: the
   paper's, at σ unshifted (the force jumps); wca_c2: WCA less
   ½φ''(r_c)(r − r_c)², so its curvature too is continuous at the cut-off. */
typedef enum { FN_REPULSION_WCA, FN_REPULSION_CUT, FN_REPULSION_WCA_C2 } FNRepulsionForm;
extern const char *const FNRepulsionForms[];
typedef struct {
  FNRepulsionForm form;
  PetscReal       epsilon; /* pJ */
  PetscReal       sigma;   /* µm */
} FNRepulsionParameters;
/* Distance beyond which the repulsion vanishes: 2^(1/6)σ (WCA) or σ (cut). */
PetscReal FNRepulsionRange(const FNRepulsionParameters *p);
/* φ(r), φ'(r), φ''(r) of the repulsion for r below its range. */
void FNRepulsionPotential(const FNRepulsionParameters *p, PetscReal r, PetscReal *phi, PetscReal *dphi, PetscReal *d2phi);

typedef struct {
  FNFibrilMaterial      fibril;
  FNFibrilStiffness     stiffness;
  FNRepulsionParameters repulsion;
  FNLinkParameters      link;
} FNMaterial;
/* Reads and checks every material option (-fibril_modulus, -fibril_diameter,
   -segment_length, -k_stretch, -k_bend, -repulsion, -lj_*, -link_*). */
PetscErrorCode FNMaterialFromOptions(FNMaterial *material);
