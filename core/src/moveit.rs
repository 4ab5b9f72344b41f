//! MoveIt `PlanningScene` and `MotionPlanRequest` YAML import (work in progress).
