#pragma once
// Placeholder: the report of a hand-eye calibration.
