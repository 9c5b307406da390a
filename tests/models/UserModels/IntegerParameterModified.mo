within UserModels;
model IntegerParameterModified "IntegerParameter with its structural k modified to 3 where it is used"
  extends IntegerParameter(k = 3);
  annotation(experiment(StopTime = 1, Interval = 0.01));
end IntegerParameterModified;
