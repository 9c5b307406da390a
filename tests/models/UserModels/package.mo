within ;
package UserModels "Typical user models, one per common Modelica feature, each with an analytic answer (tests/user_models.py)"
  annotation(Documentation(info="<html><p>Kept apart from the HexLow library: models a user brings to fmuexport.
Expected answers are in tests/user_models.py.</p></html>"));
end UserModels;
