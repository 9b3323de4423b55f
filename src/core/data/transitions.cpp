#include "corimp/data/transitions.h"

#include "corimp/data/error.h"

namespace corimp {

namespace {

std::string shapeText(Eigen::Index rows, Eigen::Index cols) {
  return "(" + std::to_string(rows) + ", " + std::to_string(cols) + ")";
}

void requireRows(const std::string& source, const std::string& key, Eigen::Index rows, Eigen::Index expected) {
  if (rows != expected)
    throw Error(source + ": '" + key + "' has " + std::to_string(rows) + " rows, 'observations' has " +
                std::to_string(expected));
}

void requireFinite(const std::string& source, const std::string& key, const MatrixF& values) {
  if (!values.allFinite()) {
    for (Eigen::Index i = 0; i < values.rows(); ++i)
      if (!values.row(i).allFinite())
        throw Error(source + ": '" + key + "' holds NaN or inf at row " + std::to_string(i));
  }
}

}  // namespace

void Transitions::validate(const std::string& source) const {
  const Eigen::Index n = rows();
  requireRows(source, "actions", actions.rows(), n);
  requireRows(source, "rewards", rewards.rows(), n);
  requireRows(source, "terminals", terminals.rows(), n);
  requireRows(source, "timeouts", timeouts.rows(), n);
  requireRows(source, "next_observations", next_observations.rows(), n);
  if (next_observations.cols() != stateDim())
    throw Error(source + ": 'next_observations' has shape " +
                shapeText(next_observations.rows(), next_observations.cols()) + ", expected " +
                shapeText(n, stateDim()));
  if (action_mask.rows() != n || action_mask.cols() != actionDim())
    throw Error(source + ": 'action_mask' has shape " + shapeText(action_mask.rows(), action_mask.cols()) +
                ", expected " + shapeText(n, actionDim()) + " like 'actions'");
  if (qpos.size() > 0) requireRows(source, "infos/qpos", qpos.rows(), n);
  if (qvel.size() > 0) requireRows(source, "infos/qvel", qvel.rows(), n);
  if (action_std.size() > 0 && (action_std.rows() != n || action_std.cols() != actionDim()))
    throw Error(source + ": 'action_std' has shape " + shapeText(action_std.rows(), action_std.cols()) + ", expected " +
                shapeText(n, actionDim()) + " like 'actions'");
  if ((action_mask.array() > 1).any()) throw Error(source + ": 'action_mask' holds values other than 0 and 1");
  requireFinite(source, "observations", observations);
  requireFinite(source, "next_observations", next_observations);
  requireFinite(source, "actions", actions);
  if (!rewards.allFinite()) requireFinite(source, "rewards", MatrixF(rewards));
  requireFinite(source, "action_std", action_std);
  if ((action_std.array() < 0.0f).any()) throw Error(source + ": 'action_std' holds negative values");
}

Transitions emptyTransitions(Eigen::Index rows, const TransitionsShape& shape) {
  Transitions t;
  t.observations.resize(rows, shape.state_dim);
  t.actions.resize(rows, shape.action_dim);
  t.rewards.resize(rows);
  t.terminals.resize(rows);
  t.timeouts.resize(rows);
  t.next_observations.resize(rows, shape.state_dim);
  t.action_mask.resize(rows, shape.action_dim);
  t.qpos.resize(shape.qpos_dim > 0 ? rows : 0, shape.qpos_dim);
  t.qvel.resize(shape.qvel_dim > 0 ? rows : 0, shape.qvel_dim);
  if (shape.action_std) t.action_std.resize(rows, shape.action_dim);
  return t;
}

void copyTransitionRows(const Transitions& from, Eigen::Index begin, Eigen::Index count, Transitions& to,
                        Eigen::Index at) {
  to.observations.middleRows(at, count) = from.observations.middleRows(begin, count);
  to.actions.middleRows(at, count) = from.actions.middleRows(begin, count);
  to.rewards.segment(at, count) = from.rewards.segment(begin, count);
  to.terminals.segment(at, count) = from.terminals.segment(begin, count);
  to.timeouts.segment(at, count) = from.timeouts.segment(begin, count);
  to.next_observations.middleRows(at, count) = from.next_observations.middleRows(begin, count);
  to.action_mask.middleRows(at, count) = from.action_mask.middleRows(begin, count);
  if (to.qpos.cols() > 0) to.qpos.middleRows(at, count) = from.qpos.middleRows(begin, count);
  if (to.qvel.cols() > 0) to.qvel.middleRows(at, count) = from.qvel.middleRows(begin, count);
  if (to.action_std.cols() > 0) to.action_std.middleRows(at, count) = from.action_std.middleRows(begin, count);
}

}  // namespace corimp
