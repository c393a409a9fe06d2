// TOML <-> RingShearConfig. Keys carry units (normal_stress_kPa, diameter_mm, ...) and are converted
// to SI here and only here. Unknown keys are errors that suggest the closest valid key; values out of
// their physical range are rejected with the reason; every error names the file, line and key.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dem/ringshear/config.hpp"

namespace dem::ringshear {

// A value set on top of a case file: from the command line (--set loading.shear_rate_deg_per_s=52.8)
// or from a sweep file (an axis value). The value is TOML text; origin/line say where it was given,
// for error messages.
struct Override {
  std::string key;
  std::string value;
  std::string origin = "command line --set";
  int line = 0;
};
using Overrides = std::vector<Override>;
Overrides parse_overrides(const std::vector<std::string>& set_args, const std::string& option = "--set");

// Reads and validates a case file (with overrides applied on top). Throws common::InputError.
RingShearConfig read_config(const std::string& path, const Overrides& overrides = {});

// The fully resolved configuration as TOML, every key written out with its unit (round-trips through
// read_config). What the case's outputs record as config.toml.
std::string to_toml(const RingShearConfig& c);

// Hashes (hex) of the resolved configuration: of everything (the case cache key), of what the
// prepared specimen depends on, and of what only the deposition depends on (not mu_r, not the rolling
// model, not sigma_n: cases that differ only in those share the deposited packing).
std::string config_hash(const RingShearConfig& c);
std::string specimen_key(const RingShearConfig& c);
std::string deposit_key(const RingShearConfig& c);

// A TOML float that reads back exactly, as short as possible ("0.3", not "0.29999999999999999").
std::string toml_number(double v);

// Every valid key, "section.key" (for suggestions in other layers, e.g. sweep axes).
std::vector<std::string> valid_keys();

// Typed access to one number of the configuration by its key ("loading.normal_stress_kPa"), through the
// schema, in the key's unit (the value to_toml writes and an override gives): numbers, integers and the
// optional numbers when set. config_number: std::nullopt for an unknown key, a text, a choice, a list or an
// unset optional number. set_config_number checks the key's range (and that an integer key gets an
// integer), throwing common::InputError naming the key, and stores exactly what read_config would store for
// the override key=toml_number(value); the cross-field checks of read_config (physical_check) are not run.
std::optional<double> config_number(const RingShearConfig& c, const std::string& key);
void set_config_number(RingShearConfig& c, const std::string& key, double value);

// Cross-field physical checks (particles that cannot fit, flanges taller than the cell, dt above the
// stable limit, ...). Returns "" if valid, otherwise the reason; `key` receives the offending key.
std::string physical_check(const RingShearConfig& c, std::string& key);

}  // namespace dem::ringshear
