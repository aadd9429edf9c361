// The registry: one line per forecasting method, in the order tables list them. Each NAME
// has its file forecasters/NAME.cpp defining ForecasterEntry forecaster_entry_NAME().
// (No include guard: forecaster.cpp includes this list twice, to declare and to list.)
PRIME_FORECASTER(prime)
PRIME_FORECASTER(cv)
PRIME_FORECASTER(ranker)
PRIME_FORECASTER(regressor)
PRIME_FORECASTER(nn)
PRIME_FORECASTER(imported)
