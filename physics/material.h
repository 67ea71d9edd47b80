#pragma once
/// \file
/// \brief Nearly incompressible hyperelastic materials of the FEM reference (physics/fem.h):
/// an isochoric (deviatoric) strain energy plus a volumetric penalty κ/2 (J − 1)².
///
/// Mooney–Rivlin in the form of ArtiSynth's MooneyRivlinMaterial restricted to the
/// coefficients the tongue models use (Buchaillard, Perrier & Payan 2009, J. Acoust. Soc. Am.
/// 126(4); the ArtiSynth tongue): W = C10 (Ī1 − 3) + C20 (Ī1 − 3)², Ī1 = J^(−2/3) tr(FᵀF).
/// Neo-Hookean: W = C10 (Ī1 − 3) (shear modulus μ = 2 C10; C20 is ignored).
/// SI units: pascals (energy per undeformed m³).

#include <string>

namespace artimate::physics {

enum class MaterialModel { mooney_rivlin, neo_hookean };

struct Material {
  MaterialModel model = MaterialModel::mooney_rivlin;
  double c10_pa = 1037.0; ///< Pa, (Ī1 − 3) coefficient (Buchaillard et al. 2009 / ArtiSynth tongue)
  double c20_pa = 486.0;  ///< Pa, (Ī1 − 3)² coefficient, as ArtiSynth's MooneyRivlinMaterial; MR only
  /// Pa, κ of the volumetric energy κ/2 (J − 1)². 4e7 Pa ≈ 19,000 × the small-strain shear
  /// modulus 2 C10 (Poisson's ratio 0.99997): nodal |J − 1| < 1e-3 in the test cases.
  double bulk_modulus_pa = 4.0e7;
};

/// \brief Throws unless c10 > 0, c20 ≥ 0 (MR), bulk modulus > 0, all finite.
/// \throws InputError naming the bad parameter and its value
void validate(const Material& material);

/// \brief "mooney_rivlin" or "neo_hookean".
std::string to_string(MaterialModel model);
/// \brief Inverse of to_string().
/// \throws InputError naming the text and the accepted names
MaterialModel parse_material_model(const std::string& text);

/// \brief Small-strain shear modulus μ = 2 C10, Pa (both models).
double shear_modulus(const Material& material);

} // namespace artimate::physics
