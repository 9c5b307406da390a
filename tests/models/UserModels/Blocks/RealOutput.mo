within UserModels.Blocks;
connector RealOutput = output Real "Real output signal";
