// The single-compartment equation of motion, P = (V - FRC)/C + R dV/dt + PEEP:
// the pressure a clinician would read for the volume and flow the driver gives.
#include "lungstream/pv/pv.h"

namespace lungstream::pv {

double pressure_cmh2o(const MechanicsParameters& mechanics, double frc_ml, double volume_ml,
                      double flow_ml_s) {
  const double elastic = (volume_ml - frc_ml) / mechanics.compliance_ml_per_cmh2o;
  const double resistive = mechanics.resistance_cmh2o_s_per_l * flow_ml_s / 1000.0;
  return elastic + resistive + mechanics.peep_cmh2o;
}

}  // namespace lungstream::pv
