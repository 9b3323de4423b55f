#pragma once
// What a valid value of a setting is, for the option tables (forEachImputerOption, forEachAgentTrainingOption): a
// tool's flag, a node's param and an experiment file's key are one table entry, checked by its rule, so all three
// refuse the same values in the same words.

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "corimp/data/error.h"
#include "corimp/data/text.h"

namespace corimp {

/// \brief A setting's rule. Each fits one kind of field (a number must be given one); a table whose rule does not
/// fit its field is an Error every run shows at once. The tables' defaults keep their rules.
enum class SettingRule {
  Unchecked,    ///< a bool, or a string (a path, a name checked where it is used): nothing to check here
  AnyNumber,    ///< any number, NaN included (a bound NaN leaves to the data)
  Count,        ///< an integer > 0: a step, episode, epoch or batch count, a width, a period a step is divided by
  CountOrZero,  ///< an integer >= 0
  AnyInteger,   ///< any integer (a seed)
  /// a finite number >= 0: a learning rate, a loss weight, a noise scale, seconds. 0 is a run still: td3bc_alpha 0
  /// is plain behaviour cloning, iql_beta 0 weighs every action alike, a learning rate 0 freezes a network.
  NonNegative,
  Fraction,  ///< a number in [0, 1]: a discount, a Polyak rate, an expectile
  Widths,    ///< layer widths: at least one, each > 0
  OneOf,     ///< a string among the setting's names
};

/// What `rule` asks, as every error about it says it ("must be positive"); `names` are OneOf's.
std::string settingRuleText(SettingRule rule, const std::vector<std::string>& names = {});
/// How `value` (as settingText spells it) breaks `rule`, after the setting's name: "must be positive, got 0", or for
/// OneOf "is 'x', expected one of a, b" (the words of every named setting's error).
std::string settingRuleBreak(SettingRule rule, const std::string& value, const std::vector<std::string>& names = {});

/// Whether `value` keeps `rule` (`names`: OneOf's). Throws Error naming `setting` if the rule does not fit T.
template <class T>
bool keepsSettingRule(SettingRule rule, const T& value, const std::vector<std::string>& names, const char* setting) {
  using R = SettingRule;
  const auto fits = [&](std::initializer_list<SettingRule> rules) {
    if (std::find(rules.begin(), rules.end(), rule) == rules.end())
      throw Error(std::string("setting ") + setting + ": its rule does not fit its type");
  };
  if constexpr (std::is_same_v<T, bool>) {
    fits({R::Unchecked});
    return true;
  } else if constexpr (std::is_same_v<T, std::string>) {
    fits({R::Unchecked, R::OneOf});
    return rule == R::Unchecked || std::find(names.begin(), names.end(), value) != names.end();
  } else if constexpr (std::is_same_v<T, std::vector<int>>) {
    fits({R::Widths});
    return !value.empty() && std::all_of(value.begin(), value.end(), [](int width) { return width > 0; });
  } else if constexpr (std::is_integral_v<T>) {
    fits({R::Count, R::CountOrZero, R::AnyInteger});
    if (rule == R::AnyInteger) return true;
    const long double number = value;  // one comparison for signed and unsigned fields
    return rule == R::Count ? number > 0 : number >= 0;
  } else {
    fits({R::AnyNumber, R::NonNegative, R::Fraction});
    if (rule == R::AnyNumber) return true;
    return std::isfinite(value) && value >= 0 && (rule != R::Fraction || value <= 1);
  }
}

/// \brief A setting whose value breaks its option's rule.
struct SettingBreak {
  std::string param;  ///< the node's param and the experiment file's key
  std::string flag;   ///< the tool's flag ("" for a param of the node only)
  std::string how;    ///< settingRuleBreak's words: "must be positive, got 0"

  /// "param (--flag) how": the one line a tool and a node refuse the value with
  std::string line() const;
};

/// The first option, in its table's order, whose field in `settings` breaks its rule; none if every field keeps
/// its own. `forEachOption(settings, visit)` is the table (forEachImputerOption, forEachAgentTrainingOption); its
/// options have param, flag (may be null), rule and validNames().
template <class Settings, class ForEachOption>
std::optional<SettingBreak> firstBrokenRule(Settings settings, ForEachOption&& forEachOption) {
  std::optional<SettingBreak> broken;
  forEachOption(settings, [&](const auto& option, const auto& field) {
    if (broken) return;
    const std::vector<std::string> names = option.validNames();
    if (!keepsSettingRule(option.rule, field, names, option.param))
      broken = SettingBreak{option.param, option.flag ? option.flag : "",
                            settingRuleBreak(option.rule, settingText(field), names)};
  });
  return broken;
}

}  // namespace corimp
