#include "corimp/data/setting_rule.h"

#include "corimp/data/text.h"

namespace corimp {

std::string settingRuleText(SettingRule rule, const std::vector<std::string>& names) {
  switch (rule) {
    case SettingRule::Count:
      return "must be positive";
    case SettingRule::CountOrZero:
      return "must not be negative";
    case SettingRule::NonNegative:
      return "must be a finite number, not negative";
    case SettingRule::Fraction:
      return "must be a number in [0, 1]";
    case SettingRule::Widths:
      return "must list at least one layer width, each positive";
    case SettingRule::OneOf:
      return "must be one of " + joined(names, ", ");
    case SettingRule::Unchecked:
    case SettingRule::AnyNumber:
    case SettingRule::AnyInteger:
      break;
  }
  return "";
}

std::string SettingBreak::line() const { return param + (flag.empty() ? "" : " (" + flag + ")") + " " + how; }

std::string settingRuleBreak(SettingRule rule, const std::string& value, const std::vector<std::string>& names) {
  if (rule == SettingRule::OneOf) return "is '" + value + "', expected one of " + joined(names, ", ");
  return settingRuleText(rule, names) + ", got " + (value.empty() ? "nothing" : value);
}

}  // namespace corimp
