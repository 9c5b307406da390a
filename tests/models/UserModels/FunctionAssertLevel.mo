within UserModels;
model FunctionAssertLevel "An assert of level warning in a function warns and goes on"
  function checked "u, with a warning where u > 0.5"
    input Real u;
    output Real y;
  algorithm
    assert(u <= 0.5, "u is above 0.5", AssertionLevel.warning);
    assert(u < 10, "u is far too large", AssertionLevel.error);
    y := u;
  end checked;
  output Real y = checked(time) "t";
  annotation(experiment(StopTime = 1, Interval = 0.01));
end FunctionAssertLevel;
