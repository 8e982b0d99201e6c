// The temperature model (common/thermal_model.hpp) from thermal-vacuum
// plateaus: the paper's calibration at the reference plateau, the optics of
// every plateau under that plateau's alignment, each of the 21 parameters
// (f, x0, y0, the polynomial's rx, ry of the paper's eq. 7) regressed on the
// temperature, and the zone cells refitted at the reference temperature so
// that the table is consistent.
//
// Why the alignment is shared: the turntable-to-sensor alignment is not a
// parameter of the temperature model (the table holds one), and over a
// small core the principal point trades against a rotation; a free
// alignment per plateau would put that trade's noise into x0(T) and y0(T).
// Why one normalisation: the polynomial's coefficients depend on its centre
// and scale; every plateau's polynomial is fitted in the reference
// plateau's, so that the coefficients are the same function at every T.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "starcal/common/thermal_model.hpp"
#include "starcal/ground/core/thermal_plateaus.hpp"
#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/fit/scurve_fit.hpp"

namespace starcal::ground {

/// The parameter vector of the temperature model, order thp:: (21 values).
using ThermalParams = std::array<double, common::kThermalParams>;
ThermalParams thermal_params(const Intrinsics& in, const PolynomialModel& p);
/// Back into optics; the polynomial keeps the centre and scale of `norm`.
void apply_thermal_params(const ThermalParams& v, const PolynomialModel& norm, Intrinsics& in, PolynomialModel& p);

/// One plateau's optics under the shared alignment, in the shared normalisation.
struct PlateauOptics {
  double temperature_c = 0.0;
  std::size_t rows = 0;
  std::size_t nodes = 0;  ///< present lattice nodes
  std::vector<std::string> sources;
  Campaign campaign;
  Intrinsics intrinsics;
  PolynomialModel polynomial;
  ThermalParams params{};
  std::vector<EvalPoint> node_points;  ///< present nodes (for leave-one-plateau-out)
};

/// A regression of the 21 parameters on d = T − T_ref: value at T_ref, d1,
/// d2 (zero for order 1) and, when the plateaus over-determine it, the
/// standard errors from the residuals.
struct ThermalRegression {
  int order = 1;
  ThermalParams value{}, d1{}, d2{};
  bool has_standard_errors = false;
  ThermalParams value_se{}, d1_se{}, d2_se{};
};

/// Least squares of each parameter on (1, d[, d²]); throws std::invalid_argument
/// with fewer plateaus than coefficients.
ThermalRegression regress_thermal(const std::vector<double>& d, const std::vector<ThermalParams>& params, int order);

/// Leave-one-plateau-out for one order: each plateau's nodes predicted with
/// the optics (intrinsics and polynomial, no zone cells) of the regression
/// over the other plateaus, under the shared alignment.
struct LeaveOnePlateauOut {
  int order = 1;
  bool available = false;
  std::string note;  ///< why not available
  AxisFigures pooled;
  std::vector<AxisFigures> per_plateau;  ///< plateau order
};

/// Figures at one validation temperature.
struct TemperatureFigures {
  double temperature_c = 0.0;  ///< the validation plateau's (mean of its rows)
  AxisFigures zone_thermal;  ///< the temperature model at its own temperature
  AxisFigures zone;          ///< the single reference-plateau table
};

struct ThermalFit {
  std::vector<PlateauOptics> plateaus;  ///< coldest first
  std::size_t reference = 0;            ///< index of the reference plateau
  CalibrationFit reference_fit;  ///< the paper's method on the reference plateau, evaluated at every validation point
  ThermalRegression regression;  ///< the order chosen
  std::vector<LeaveOnePlateauOut> leave_one_out;  ///< order 1, then 2
  std::string order_note;        ///< how the order was chosen
  CalibrationModel model;        ///< the table: optics at T_ref, cells refitted, thermal set
  MethodResult zone_thermal;     ///< "zone_thermal": each point at its own temperature
  std::vector<double> validation_temperature_c;  ///< per validation point: its own temperature
  std::vector<double> validation_plateau_c;      ///< per validation point: its validation plateau's
  std::vector<TemperatureFigures> by_temperature;  ///< per distinct validation temperature
};

/// The optics at temperature t (the reference evaluation: thermal_parameter
/// on the table's own optics at the used temperature).
void thermal_optics_at(const CalibrationModel& table, double t, Intrinsics& in, PolynomialModel& p, bool& outside);

/// The plateau whose temperature is nearest the middle of the range: the
/// temperature model's reference (and the one a sub-pixel scan is fitted on).
std::size_t reference_plateau(const std::vector<Plateau>& plateaus);

/// Fits the temperature model to two or more plateaus (known temperatures,
/// coldest first) and evaluates it on the validation points at their own
/// temperatures. Throws std::runtime_error ("FILE: reason") when a plateau
/// cannot be fitted.
///
/// With `scurve` (the compensation fitted on the reference plateau's
/// campaign): its S-curve is removed from every plateau's nodes and from
/// every validation point before the plateau optics, the regression and the
/// zone cells; the shared alignment and normalisation are those of its
/// corrected reference fit, and the table carries the S-curve too. The
/// pixel-phase bias follows the PSF, which the temperature model leaves
/// alone, so one scan at one temperature serves every plateau.
/// `reference_fit` (the method "zone") stays on the uncorrected centroids.
ThermalFit fit_thermal(const std::vector<Plateau>& plateaus, const TemperatureValidation& validation,
                       const FitOptions& options = {}, const CampaignOptions& campaign_options = {},
                       const ScurveCompensation* scurve = nullptr);

}  // namespace starcal::ground
